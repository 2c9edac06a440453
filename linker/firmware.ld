/*
 * linker/firmware.ld: the common linker script of every board. A board's memory.ld sets the
 * memory symbols (__flash, __flash_size, __ram, __ram_size, __stack_size) and includes this file.
 * Sections, startup data copy and the stack come from picolibc's script, unchanged; the trap
 * stack is reserved here so a trap taken with a bad sp (e.g. sp pointing at a device) is safe.
 */
INCLUDE picolibc.ld

SECTIONS
{
    .trap_stack (NOLOAD) : ALIGN(16) {
        __trap_stack_bottom = .;
        . += 2K;
        __trap_stack_top = .;
    } >ram
}
