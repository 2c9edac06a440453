/*
 * host-tools/tristream/ports.c - serial port enumeration through libserialport (see ports.h).
 */
#include "host-tools/tristream/ports.h"

#include <libserialport.h>
#include <stdio.h>

#include "host-tools/tristream/tool.h"

static void
json_str(const char *s)
{
    putchar('"');
    for (; s && *s; s++) {
        if (*s == '"' || *s == '\\') {
            printf("\\%c", *s);
        } else if ((unsigned char)*s < 0x20) {
            printf("\\u%04x", (unsigned char)*s);
        } else {
            putchar(*s);
        }
    }
    putchar('"');
}

static const char *
transport_name(enum sp_transport t)
{
    switch (t) {
    case SP_TRANSPORT_USB:
        return "usb";
    case SP_TRANSPORT_BLUETOOTH:
        return "bluetooth";
    default:
        return "native";
    }
}

int
ports_list(int json)
{
    struct sp_port **list = NULL;
    int i;

    if (sp_list_ports(&list) != SP_OK) {
        char *msg = sp_last_error_message();
        int rc = tool_error(EXIT_LINK, "cannot list serial ports: %s", msg ? msg : "unknown");

        sp_free_error_message(msg);
        return rc;
    }
    if (json) {
        printf("[");
    }
    for (i = 0; list[i]; i++) {
        struct sp_port *sp = list[i];
        enum sp_transport t = sp_get_port_transport(sp);
        const char *desc = sp_get_port_description(sp);
        int vid = -1, pid = -1;

        if (t == SP_TRANSPORT_USB) {
            sp_get_port_usb_vid_pid(sp, &vid, &pid);
        }
        if (json) {
            printf("%s\n  {\"name\": ", i ? "," : "");
            json_str(sp_get_port_name(sp));
            printf(", \"transport\": \"%s\"", transport_name(t));
            if (vid >= 0) {
                printf(", \"vid\": \"%04x\", \"pid\": \"%04x\", \"manufacturer\": ", vid, pid);
                json_str(sp_get_port_usb_manufacturer(sp));
                printf(", \"product\": ");
                json_str(sp_get_port_usb_product(sp));
                printf(", \"serial\": ");
                json_str(sp_get_port_usb_serial(sp));
            }
            printf(", \"description\": ");
            json_str(desc);
            printf("}");
        } else {
            printf("serial:%-20s %-9s", sp_get_port_name(sp), transport_name(t));
            if (vid >= 0) {
                printf(" %04x:%04x", vid, pid);
            }
            printf("  %s\n", desc ? desc : "");
        }
    }
    if (json) {
        printf("%s]\n", i ? "\n" : "");
    } else if (i == 0) {
        printf("no serial ports found (ptys are not listed; pass serial:/dev/pts/N directly)\n");
    }
    sp_free_port_list(list);
    return EXIT_OK;
}
