/*
 * hal/uart_stdio.c: picolibc's stdin, stdout and stderr on the UART. Defining them here keeps
 * the oslib's own streams (semihosting console) out of the image; semihosting then serves only
 * exit codes and host file I/O.
 */
#include <stdio.h>

#include "hal/uart.h"

static int
stdio_put(char c, FILE *file)
{
    (void)file;
    if (c == '\n') {
        uart_putc('\r');
    }
    uart_putc(c);
    return (unsigned char)c;
}

static int
stdio_get(FILE *file)
{
    unsigned char c;

    (void)file;
    /* Non-blocking by design: callers that want to wait poll with their own bound. */
    return uart_read(&c, 1) == 1 ? c : EOF;
}

static FILE uart_stream = FDEV_SETUP_STREAM(stdio_put, stdio_get, NULL, _FDEV_SETUP_RW);

FILE *const stdin = &uart_stream;
FILE *const stdout = &uart_stream;
FILE *const stderr = &uart_stream;
