/* boards/arty-a7/memory.ld: memory facts of the Arty A7 SoC (DDR3L main RAM at 0x40000000). */
__flash      = 0x40000000;  __flash_size = 2M;     /* code and read-only data, loaded by JTAG */
__ram        = 0x40200000;  __ram_size   = 254M;   /* data, bss (framebuffers), heap, stack */
__stack_size = 16K;
INCLUDE linker/firmware.ld
