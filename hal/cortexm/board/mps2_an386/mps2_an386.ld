/* mps2_an386.ld: QEMU's mps2-an386 (Cortex-M4, AN386 FPGA image) for the target test vectors
 * and the benchmark: ZBT SSRAM1 at 0x00000000 (4 MB; used as "flash", code and constants),
 * SSRAM2/3 at 0x20000000 (4 MB; data, bss, stack). QEMU loads the ELF and takes SP and PC from
 * the vector table at 0. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(hal_cm_reset_handler)
_stack_size = 0x4000;

SECTIONS
{
  .isr_vector : { . = ALIGN(4); KEEP(*(.isr_vector)) . = ALIGN(4); } > FLASH
  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    /* const tables holding pointers: GCC names them .data.rel.ro; they are read-only, so
       flash, not RAM */
    *(.data.rel.ro .data.rel.ro.*)
    /* a library built position-independent (-fPIC) reaches globals through a GOT, addressed
       PC-relative; statically linked, its entries are constants: flash too */
    *(.got .got.plt .igot.plt)
    . = ALIGN(4);
  } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  /* the stack first, at the bottom of RAM: an overflow runs off the start of SRAM into
     unmapped space (a fault) instead of silently into .bss */
  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    _sstack = .;
    . = . + _stack_size;
    . = ALIGN(8);
    _estack = .;
  } > RAM

  _sidata = LOADADDR(.data);
  .data :
  {
    . = ALIGN(4);
    _sdata = .;
    *(.data .data.*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    _sbss = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM

}
