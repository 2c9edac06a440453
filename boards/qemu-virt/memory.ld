/* boards/qemu-virt/memory.ld: memory facts of QEMU virt with -m 128M (RAM at 0x80000000). */
__flash      = 0x80000000;  __flash_size = 2M;     /* code and read-only data, loaded by -kernel */
__ram        = 0x80200000;  __ram_size   = 126M;   /* data, bss (framebuffers), heap, stack */
__stack_size = 16K;
INCLUDE linker/firmware.ld
