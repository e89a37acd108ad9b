/* stm32f407.ld: STM32F405/407 (1 MB flash, 128 KB SRAM1+2), devreach's board image.
 * Flash sectors 0-9 (0x08000000-0x080BFFFF, 768 KB) hold the image; sectors 10 and 11
 * (0x080C0000, 0x080E0000, 128 KB each) are the map's two slots (hal/cortexm/flash_f4.c), so
 * the FLASH region stops before them and flashing the image never erases the map.
 * RAM use = .data + .bss + the stack reserve (the size report's data + bss). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 768K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

ENTRY(hal_cm_reset_handler)
_stack_size = 0x1000; /* 4 KB: the local-linear read-out with spreading needs ~2 KB (bench_target) */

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
