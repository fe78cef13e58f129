/*
 * main_m0.c - the firmware on a Cortex-M0 without FPU (the no-FPU stand-in for the F2812).
 *
 * The 1 ms timer interrupt (SysTick) runs one control tick through the hardware layer
 * (hal_m0.c); the main loop sleeps.  Built by `make target-check`, which also proves that no
 * floating-point or libm code is linked and that data, bss and the worst-case stack fit the
 * 8 KiB the F2812's fast RAM leaves for them (target/m0.ld).
 */
#include <stdint.h>

#include "control.h"

static fw_t fw;

void SysTick_Handler(void);
void Reset_Handler(void);
int main(void);

void SysTick_Handler(void)
{
    fw_step_hal(&fw);
}

int main(void)
{
    const pose_t start = {K_FIELD_X / 2, K_FIELD_Y / 2, 0};
    fw_init(&fw, &start, K_P_MAX / 64, K_P_MAX / 64);
    for (;;) {
        __asm__ volatile("wfi");
    }
}

/* Start-up: copy .data, clear .bss, run main (symbols from m0.ld). */
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;

void Reset_Handler(void)
{
    uint32_t *src = &_sidata, *dst = &_sdata;
    while (dst < &_edata) {
        *dst++ = *src++;
    }
    for (dst = &_sbss; dst < &_ebss; dst++) {
        *dst = 0;
    }
    (void)main();
}

static void Default_Handler(void)
{
    for (;;) {
    }
}

/* The vector table: initial stack pointer, then reset and the system exceptions up to
 * SysTick (exception 15). */
typedef struct {
    uint32_t *initial_sp;
    void (*handler[15])(void);
} vectors_t;

__attribute__((section(".vectors"), used)) static const vectors_t vectors = {
    &_estack,
    {Reset_Handler, Default_Handler, Default_Handler, 0, 0, 0, 0, 0, 0, 0, Default_Handler, 0, 0,
     Default_Handler, SysTick_Handler},
};
