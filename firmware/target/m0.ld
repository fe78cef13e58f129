/* m0.ld - memory map of the Cortex-M0 target build.
 * RAM is 8 KiB: what the F2812's 18 Ki words of fast SARAM leave for data, bss and stack
 * (issue: "data, bss and stack together must fit in 8 KiB").  The stack gets what the
 * worst-case stack analysis needs (STACK_SIZE, passed by mk/target.mk); if data + bss + stack
 * do not fit, the link fails. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 8K
}
ENTRY(Reset_Handler)
SECTIONS
{
    .text : { KEEP(*(.vectors)) *(.text*) *(.rodata*) } > FLASH
    _sidata = LOADADDR(.data);
    .data : { _sdata = .; *(.data*) _edata = .; } > RAM AT > FLASH
    .bss (NOLOAD) : { _sbss = .; *(.bss*) *(COMMON) _ebss = .; } > RAM
    .stack (NOLOAD) : { . = ALIGN(8); . = . + STACK_SIZE; _estack = .; } > RAM
}
