/* Minimal Cortex-M4 start-up for the test image (see cortex_m4.ld): vector table, .data copy,
 * .bss clear, FPU enable, static constructors (none are expected), main(), then a halt loop.
 * It replaces newlib's crt0, whose exit path registers handlers with a malloc'ing atexit. */
#include <stdint.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__init_array_start[])(void);
extern void (*__init_array_end[])(void);
int main(void);

void Reset_Handler(void);
void Default_Handler(void);

void Reset_Handler(void) {
  const uint32_t* src = &_sidata;
  uint32_t* dst;
  void (**ctor)(void);
  for (dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (dst = &_sbss; dst < &_ebss;) *dst++ = 0u;
  /* CPACR: full access to CP10 and CP11 (the single-precision FPU) before any float code. */
  *(volatile uint32_t*)0xE000ED88u |= (0xFu << 20);
  __asm volatile("dsb\n\tisb" ::: "memory");
  for (ctor = __init_array_start; ctor < __init_array_end; ++ctor) (*ctor)();
  (void)main();
  for (;;) {
  }
}

void Default_Handler(void) {
  for (;;) {
  }
}

/* The stack pointer, then the 15 system exception vectors of the ARMv7-M core. */
struct vector_table {
  uint32_t* initial_sp;
  void (*handlers[15])(void);
};

__attribute__((section(".isr_vector"), used)) const struct vector_table vectors = {
    &_estack,
    {Reset_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, 0, 0, 0, 0, Default_Handler, Default_Handler, 0, Default_Handler,
     Default_Handler}};
