/*
 * host-tools/tristream/serial_rate.h - setting a serial port's line rate, standard or not: on
 * Linux through termios2 with BOTHER (any integer rate the driver can make: the FTDI bridges'
 * 12 MHz / n rates, a pty accepts any), elsewhere the POSIX B* codes only. Its own file because
 * <asm/termbits.h> and <termios.h> cannot be included together.
 */
#ifndef TRISTREAM_SERIAL_RATE_H
#define TRISTREAM_SERIAL_RATE_H

/* Sets fd's input and output rate to baud, leaving every other setting. 0 or an errno. */
int serial_set_rate(int fd, unsigned long baud);

#endif
