/*
 * host-tools/tristream/ports.h - `tristream ports`: the serial ports of this machine with their
 * USB vendor/product ids and descriptions, enumerated by libserialport (which is never used to
 * open a port: see port.c).
 */
#ifndef TRISTREAM_PORTS_H
#define TRISTREAM_PORTS_H

/* Prints one line per port ("serial:/dev/ttyUSB0  usb 0403:6010  Digilent ...") to stdout, or
 * a JSON array when json is set. Returns an EXIT_* code. */
int ports_list(int json);

#endif
