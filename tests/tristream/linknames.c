/*
 * tests/tristream/linknames.c - prints the tables of firmware/link/README.md that name the link's
 * frame types and STATUS counters, from their one source (LINK_TYPE_LIST and LINK_CTR_LIST in
 * firmware/link/wire.h, MSG_STATUS_LIST in firmware/link/msg.h) through the functions the host
 * uses (wire_type_name, msg_status_name): what the README says is what `tristream info` and
 * `-v -v` print. tests/tristream/names-check.sh compares; `--update` there rewrites the README.
 */
#include <stdio.h>

#include "firmware/link/msg.h"
#include "firmware/link/wire.h"

int
main(int argc, char **argv)
{
    (void)argv;
    if (argc != 1) {
        fprintf(stderr, "usage: linknames (prints the markdown tables on stdout)\n");
        return 2;
    }
    printf("| Type | Name (`-v -v` trace) | Direction, reliability |\n|---|---|---|\n");
#define TYPE_ROW_(name, value, doc) \
    printf("| 0x%02X | %s | %s |\n", value, wire_type_name(value), doc);
    LINK_TYPE_LIST(TYPE_ROW_)
#undef TYPE_ROW_
    printf("\n| Id | Name (`info` text and `--json` key) | Counts |\n|---|---|---|\n");
#define CTR_ROW_(name, lower, doc) \
    printf("| %u | `%s` | %s |\n", LINK_C_##name, msg_status_name(LINK_C_##name), doc);
    LINK_CTR_LIST(CTR_ROW_)
#undef CTR_ROW_
#define APP_ROW_(name, id, lower, doc) \
    printf("| 0x%02X | `%s` | %s |\n", id, msg_status_name(id), doc);
    MSG_STATUS_LIST(APP_ROW_)
#undef APP_ROW_
    return ferror(stdout) || fflush(stdout) ? 1 : 0;
}
