/* Memory map of the ARM MPS2 board with the AN500 FPGA image (Cortex-M7)
 * as QEMU 7.2 emulates it (hw/arm/mps2.c): ZBT SSRAM1 at 0x00000000 holds
 * the code (the vector table must sit at VTOR = 0), ZBT SSRAM2&3 at
 * 0x20000000 the data. Both regions are cut to sizes a prosthesis MCU of
 * the Cortex-M7 class has (flash 512 KiB, SRAM 256 KiB), so a firmware
 * that outgrows them fails to link. The last 32 KiB of the flash are the
 * CAN receiver's two image slots (NV, controllers/nor_flash.h): erased and
 * programmed at run time, never loaded, not counted as RAM. */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 480K
  NV    (rw)  : ORIGIN = 0x00078000, LENGTH = 32K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 256K
}

/* Main stack at the top of RAM; the firmware paints it at reset and reports
 * the high-water mark (firmware/stack_paint.h). */
__stack_size__ = 16K;

SECTIONS
{
  .isr_vector : ALIGN(4)
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text : ALIGN(4)
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .ARM.exidx : ALIGN(4)
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  .nv_slots (NOLOAD) : ALIGN(4096)
  {
    KEEP(*(.nv_slots))
  } > NV

  .data : ALIGN(4)
  {
    __data_start__ = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end__ = .;
  } > RAM AT > FLASH
  __data_load__ = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start__ = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end__ = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_limit__ = .;
    . = . + __stack_size__;
    . = ALIGN(8);
    __stack_top__ = .;
  } > RAM

  /* No heap: nothing may be placed after the stack, and there is no _sbrk. */
  /DISCARD/ : { *(.ARM.attributes.discard) }
}
