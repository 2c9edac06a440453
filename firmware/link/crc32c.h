/*
 * firmware/link/crc32c.h - CRC-32C (Castagnoli) for the TRILINK link.
 *
 * Reflected polynomial 0x82F63B78, initial value 0xFFFFFFFF, final XOR 0xFFFFFFFF.
 * Check value: crc32c("123456789") == 0xE3069283. Residue (CRC of data followed by its own
 * little-endian CRC, before the final XOR) == 0xB798B438. Integer only, no allocation: the
 * same file builds for rv32 firmware and for the host.
 */
#ifndef FIRMWARE_LINK_CRC32C_H
#define FIRMWARE_LINK_CRC32C_H

#include <stddef.h>
#include <stdint.h>

#define CRC32C_INIT    0xFFFFFFFFu
#define CRC32C_XOROUT  0xFFFFFFFFu
#define CRC32C_CHECK   0xE3069283u /* crc32c("123456789") */
#define CRC32C_RESIDUE 0xB798B438u

/* Incremental form: state = CRC32C_INIT; state = crc32c_update(state, p, n)...;
 * crc = state ^ CRC32C_XOROUT. Table driven (1 KiB const table, about 9 cycles/byte). */
uint32_t crc32c_update(uint32_t state, const void *buf, size_t n);

/* Byte at a time, for the link's decoder which sees one byte at a time. */
uint32_t crc32c_update_byte(uint32_t state, uint8_t byte);

/* One-shot: crc32c_update(CRC32C_INIT, buf, n) ^ CRC32C_XOROUT. */
uint32_t crc32c(const void *buf, size_t n);

/* Bit-at-a-time reference (no table). Used by the tests to cross-check the table. */
uint32_t crc32c_update_bitwise(uint32_t state, const void *buf, size_t n);

#endif /* FIRMWARE_LINK_CRC32C_H */
