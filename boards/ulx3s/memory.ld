/* boards/ulx3s/memory.ld: memory facts of the ULX3S SoC (32 MiB SDRAM at 0x40000000). */
__flash      = 0x40000000;  __flash_size = 2M;     /* code and read-only data, loaded by JTAG */
__ram        = 0x40200000;  __ram_size   = 30M;    /* data, bss (framebuffers), heap, stack */
__stack_size = 16K;
INCLUDE linker/firmware.ld
