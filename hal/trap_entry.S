/*
 * hal/trap_entry.S: the M-mode trap vector. Swaps to the trap stack kept in mscratch, saves x1..x31,
 * records minstret, calls trap_handle(), and, when that returns nonzero (an emulated device
 * access), adds the instructions spent here to the emulation overhead before returning.
 *
 * TRAP_FIXED_INSTR counts the instructions of this file that run outside the two minstret
 * reads: 1 (csrrw) + 1 (addi) + 1 (sw t0) before the first read; after the second read:
 * 1 (mv) + 1 (call emu_account... see below) is inside C, so only the restore path counts:
 * lw mscratch value (2) + 30 loads + addi + csrrw + mret = 35. The faulting access itself is
 * worth one instruction, hence the -1. tests/foundation checks the sum exactly.
 */
    .section .text.trap, "ax"
    .balign 4
    .globl trap_entry
trap_entry:
    csrrw sp, mscratch, sp
    addi  sp, sp, -128
    sw    t0, 20(sp)
    csrr  t0, minstret
    sw    t0, 0(sp)
    sw    x1, 4(sp)
    sw    x3, 12(sp)
    sw    x4, 16(sp)
    sw    x6, 24(sp)
    sw    x7, 28(sp)
    sw    x8, 32(sp)
    sw    x9, 36(sp)
    sw    x10, 40(sp)
    sw    x11, 44(sp)
    sw    x12, 48(sp)
    sw    x13, 52(sp)
    sw    x14, 56(sp)
    sw    x15, 60(sp)
    sw    x16, 64(sp)
    sw    x17, 68(sp)
    sw    x18, 72(sp)
    sw    x19, 76(sp)
    sw    x20, 80(sp)
    sw    x21, 84(sp)
    sw    x22, 88(sp)
    sw    x23, 92(sp)
    sw    x24, 96(sp)
    sw    x25, 100(sp)
    sw    x26, 104(sp)
    sw    x27, 108(sp)
    sw    x28, 112(sp)
    sw    x29, 116(sp)
    sw    x30, 120(sp)
    sw    x31, 124(sp)
    csrr  t0, mscratch
    sw    t0, 8(sp)
    mv    a0, sp
    call  trap_handle
    beqz  a0, 1f
    lw    t1, 0(sp)
    csrr  t0, minstret
    sub   a0, t0, t1
    call  emu_account
1:
    lw    t0, 8(sp)
    csrw  mscratch, t0
    lw    x1, 4(sp)
    lw    x3, 12(sp)
    lw    x4, 16(sp)
    lw    x5, 20(sp)
    lw    x6, 24(sp)
    lw    x7, 28(sp)
    lw    x8, 32(sp)
    lw    x9, 36(sp)
    lw    x10, 40(sp)
    lw    x11, 44(sp)
    lw    x12, 48(sp)
    lw    x13, 52(sp)
    lw    x14, 56(sp)
    lw    x15, 60(sp)
    lw    x16, 64(sp)
    lw    x17, 68(sp)
    lw    x18, 72(sp)
    lw    x19, 76(sp)
    lw    x20, 80(sp)
    lw    x21, 84(sp)
    lw    x22, 88(sp)
    lw    x23, 92(sp)
    lw    x24, 96(sp)
    lw    x25, 100(sp)
    lw    x26, 104(sp)
    lw    x27, 108(sp)
    lw    x28, 112(sp)
    lw    x29, 116(sp)
    lw    x30, 120(sp)
    lw    x31, 124(sp)
    addi  sp, sp, 128
    csrrw sp, mscratch, sp
    mret
