/* A QEMU TCG plugin that counts the guest instructions executed, for the ARM
 * instruction counts of beeline (no hardware counters and no callgrind for
 * ARM on the build machines). Each translated block gets an inline add of its
 * instruction count, run every time the block executes; the total is written
 * at exit (stderr, through QEMU's log):
 *
 *   qemu-aarch64 -L /usr/aarch64-linux-gnu -plugin build/qemu-insn-count/libinsn_count.so -d plugin PROGRAM ARGS
 *   -> "insn_count: 123456789 instructions"
 *
 * Debian 12's qemu (7.2) exports the qemu_plugin_* functions and accepts
 * -plugin but ships no qemu-plugin.h, so the few declarations used are
 * written out in qemu_plugin_api.h, as QEMU 7.2's include/qemu/qemu-plugin.h
 * has them (plugin API version 1). One counter for all vCPUs: meant for
 * single-threaded guests (qemu-user runs each guest thread as a vCPU). */
#include <inttypes.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "qemu_plugin_api.h"

QEMU_PLUGIN_EXPORT int qemu_plugin_version = QEMU_PLUGIN_VERSION;

static uint64_t insn_count;

static void tb_trans(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
  (void)id;
  qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &insn_count,
                                           (uint64_t)qemu_plugin_tb_n_insns(tb));
}

static void at_exit(qemu_plugin_id_t id, void *userdata) {
  char line[64];
  (void)id;
  (void)userdata;
  snprintf(line, sizeof line, "insn_count: %" PRIu64 " instructions\n", insn_count);
  qemu_plugin_outs(line);
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv) {
  (void)argc;
  (void)argv;
  if (info->version.cur < QEMU_PLUGIN_VERSION) return -1;
  qemu_plugin_register_vcpu_tb_trans_cb(id, tb_trans);
  qemu_plugin_register_atexit_cb(id, at_exit, NULL);
  return 0;
}
