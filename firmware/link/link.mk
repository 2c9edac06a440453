# firmware/link/link.mk: TRILINK v1, one sans-IO implementation for the firmware and the host.
# Host programs (tristream, tests, fuzzers) link $(LINK_SRC) directly.
LINK_SRC := firmware/link/crc32c.c firmware/link/cobs.c firmware/link/wire.c \
            firmware/link/msg.c firmware/link/msg_mesh.c firmware/link/link.c \
            firmware/link/baud.c firmware/link/rle.c firmware/link/msg_rle.c
FW_SRC += $(LINK_SRC)

# The payload layout generator (firmware/link/msg_layout.def -> firmware/link/gen/msg_layout.h
# and the tables of PROTOCOL.md section 12; tests/link/msgs-check.sh fails when they are stale).
HOST_PROGS += msgmap
msgmap_SRC := host-tools/msgmap/msgmap.c

.PHONY: msgs
msgs: $(HOSTBUILD)/msgmap
	HOSTBUILD=$(HOSTBUILD) tests/link/msgs-check.sh --update
