/* A QEMU TCG plugin that counts the guest instructions executed per
 * translated block, for a per-function split of the instruction counts of
 * insn_count.c (which only totals them). Each translated block gets its own
 * counter, an inline add of 1 per execution; at exit every block that ran is
 * written as one line, "PC INSTRUCTIONS" (hex guest address, decimal count),
 * to the file named by the plugin's argument, out=PATH:
 *
 *   qemu-system-arm ... -plugin build/qemu-insn-count/libinsn_profile.so,out=/tmp/p.txt -d plugin ...
 *
 * A block translated again (after a flush) gets a second line with the same
 * PC; tools/qemu-insn-count/profile_firmware.sh adds them up and maps the
 * PCs to functions. The API declarations are in qemu_plugin_api.h. One counter per
 * block for all vCPUs: meant for single-threaded guests. */
#include <inttypes.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qemu_plugin_api.h"

QEMU_PLUGIN_EXPORT int qemu_plugin_version = QEMU_PLUGIN_VERSION;

struct block {
  uint64_t pc, insns, runs;
};

/* Blocks live in chunks that never move (the inline adds point into them). */
enum { chunk_blocks = 1 << 16 };
static struct block **chunks;
static size_t n_chunks, used = chunk_blocks;
static char out_path[4096];

static void tb_trans(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
  (void)id;
  if (used == chunk_blocks) {
    struct block **grown = realloc(chunks, (n_chunks + 1) * sizeof *chunks);
    struct block *chunk = grown ? calloc(chunk_blocks, sizeof *chunk) : NULL;
    if (grown) chunks = grown;
    if (!chunk) return; /* out of memory: the block goes uncounted, and the totals say so */
    chunks[n_chunks++] = chunk;
    used = 0;
  }
  struct block *b = &chunks[n_chunks - 1][used++];
  b->pc = qemu_plugin_tb_vaddr(tb);
  b->insns = (uint64_t)qemu_plugin_tb_n_insns(tb);
  qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &b->runs, 1);
}

static void at_exit(qemu_plugin_id_t id, void *userdata) {
  (void)id;
  (void)userdata;
  FILE *f = fopen(out_path, "w");
  if (!f) {
    qemu_plugin_outs("insn_profile: cannot write the output file\n");
    return;
  }
  for (size_t c = 0; c < n_chunks; ++c) {
    const size_t n = c + 1 == n_chunks ? used : chunk_blocks;
    for (size_t i = 0; i < n; ++i)
      if (chunks[c][i].runs) fprintf(f, "%" PRIx64 " %" PRIu64 "\n", chunks[c][i].pc, chunks[c][i].runs * chunks[c][i].insns);
  }
  fclose(f);
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv) {
  if (info->version.cur < QEMU_PLUGIN_VERSION) return -1;
  if (argc != 1 || strncmp(argv[0], "out=", 4) != 0 || strlen(argv[0] + 4) >= sizeof out_path) {
    qemu_plugin_outs("insn_profile: give the output file as the plugin's argument, out=PATH\n");
    return -1;
  }
  strcpy(out_path, argv[0] + 4);
  qemu_plugin_register_vcpu_tb_trans_cb(id, tb_trans);
  qemu_plugin_register_atexit_cb(id, at_exit, NULL);
  return 0;
}
