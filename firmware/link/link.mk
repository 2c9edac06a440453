# firmware/link/link.mk: TRILINK v1, one sans-IO implementation for the firmware and the host.
# Host programs (tristream, tests, fuzzers) link $(LINK_SRC) directly.
LINK_SRC := firmware/link/crc32c.c firmware/link/cobs.c firmware/link/wire.c \
            firmware/link/msg.c firmware/link/link.c
FW_SRC += $(LINK_SRC)
