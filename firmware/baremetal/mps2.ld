/* qemu MPS2 (AN386 Cortex-M4, AN500 Cortex-M7): 4 MiB code memory at 0x0, 4 MiB RAM at
   0x20000000. The stack is its own section so that RAM use splits into static (.data+.bss) and
   stack (painted and measured at run time). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
ENTRY(Reset_Handler)
STACK_SIZE = 16K;

SECTIONS
{
  .text :
  {
    KEEP(*(.isr_vector))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH
  .init_array :
  {
    . = ALIGN(4);
    sideslip_init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    sideslip_init_array_end = .;
  } > FLASH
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
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM
  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    _sstack = .;
    . = . + STACK_SIZE;
    _estack = .;
  } > RAM
}
