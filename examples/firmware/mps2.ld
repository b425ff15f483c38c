/* Linker script of the beeline firmware on QEMU's MPS2 boards (AN500,
 * Cortex-M7; AN386, Cortex-M4F): 4 MiB of code memory at 0x00000000 and
 * 4 MiB of RAM at 0x20000000. The budget is an STM32H7's, checked here so
 * that a build over it fails to link:
 *   flash (code, constants, tables, .data's initial values) <= 2 MiB,
 *   RAM (.data, .bss, stack, raw frame buffers)             <= 1 MiB,
 *   working RAM (the same without the raw frame buffers)    <= 512 KiB.
 * Sections: .tables holds the remap and ray tables of `beeline tables`
 * (matched by their array names); .frames the raw camera frames. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

beeline_flash_budget = 2M;
beeline_ram_budget = 1M;
beeline_work_ram_budget = 512K;
beeline_stack_size = DEFINED(beeline_stack_size) ? beeline_stack_size : 16K;

ENTRY(Reset_Handler)

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

  .text : ALIGN(4)
  {
    *(.text .text.*)
    *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
    KEEP(*(.init)) KEEP(*(.fini))
  } > FLASH

  .tables : ALIGN(8)
  {
    *(.rodata.*_pixel_code* .rodata.*_row_start* .rodata.*_taps* .rodata.*ray_table*)
  } > FLASH

  .rodata : ALIGN(4) { *(.rodata .rodata.*) } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > FLASH

  .init_array : ALIGN(4)
  {
    __preinit_array_start = .; KEEP(*(.preinit_array)) __preinit_array_end = .;
    __init_array_start = .; KEEP(*(SORT(.init_array.*))) KEEP(*(.init_array)) __init_array_end = .;
    __fini_array_start = .; KEEP(*(SORT(.fini_array.*))) KEEP(*(.fini_array)) __fini_array_end = .;
  } > FLASH

  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);
  beeline_flash_used = __data_load + SIZEOF(.data) - ORIGIN(FLASH);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_start = .;
    . += beeline_stack_size;
    __StackTop = .;
  } > RAM
  beeline_work_ram_used = . - ORIGIN(RAM);

  .frames (NOLOAD) : ALIGN(8) { *(.frames .frames.*) } > RAM
  beeline_ram_used = . - ORIGIN(RAM);

  end = .;
  __end__ = .;

  /DISCARD/ : { *(.ARM.attributes.discard) }
}

ASSERT(beeline_flash_used <= beeline_flash_budget, "beeline firmware: flash over the 2 MiB budget")
ASSERT(beeline_ram_used <= beeline_ram_budget, "beeline firmware: RAM over the 1 MiB budget")
ASSERT(beeline_work_ram_used <= beeline_work_ram_budget, "beeline firmware: working RAM over the 512 KiB budget")
