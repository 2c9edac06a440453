/*
 * host-tools/tristream/serial_rate.c - a serial port's line rate (see serial_rate.h).
 */
#include "host-tools/tristream/serial_rate.h"

#include <errno.h>
#include <sys/ioctl.h>

#if defined(__linux__)
#include <asm/termbits.h>

int
serial_set_rate(int fd, unsigned long baud)
{
    struct termios2 t;

    if (baud == 0 || ioctl(fd, TCGETS2, &t) != 0) {
        return baud == 0 ? EINVAL : errno;
    }
    t.c_cflag &= ~(tcflag_t)(CBAUD | (CBAUD << IBSHIFT));
    t.c_cflag |= BOTHER | (BOTHER << IBSHIFT);
    t.c_ispeed = (speed_t)baud;
    t.c_ospeed = (speed_t)baud;
    return ioctl(fd, TCSETS2, &t) != 0 ? errno : 0;
}
#else
#include <termios.h>

int
serial_set_rate(int fd, unsigned long baud)
{
    struct termios t;
    speed_t code = baud == 115200 ? B115200 : baud == 230400 ? B230400 : 0;

    if (code == 0 || tcgetattr(fd, &t) != 0) {
        return code == 0 ? EINVAL : errno;
    }
    cfsetispeed(&t, code);
    cfsetospeed(&t, code);
    return tcsetattr(fd, TCSANOW, &t) != 0 ? errno : 0;
}
#endif
