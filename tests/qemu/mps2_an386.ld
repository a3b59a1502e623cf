/* Cortex-M4 image for qemu-system-arm -M mps2-an386: code and constants in the 4 MB
   SSRAM1 at 0x00000000 (where the vector table must sit), data, bss and stack in the
   SSRAM2/3 at 0x20000000. */
MEMORY
{
    CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 2M
}
ENTRY(reset_handler)
__stack_top = ORIGIN(RAM) + LENGTH(RAM);

SECTIONS
{
    .vectors : { KEEP(*(.vectors)) } > CODE
    .text : { *(.text*) *(.rodata*) . = ALIGN(8); } > CODE
    .ARM.exidx : { *(.ARM.exidx*) } > CODE
    __data_load = .;
    .data : AT(__data_load) { __data_start = .; *(.data*) . = ALIGN(8); __data_end = .; } > RAM
    .bss (NOLOAD) : { __bss_start = .; *(.bss*) *(COMMON) . = ALIGN(8); __bss_end = .; } > RAM
    __heap_start = .;
}
