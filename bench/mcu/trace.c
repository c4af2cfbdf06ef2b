/*
 * bench/mcu/trace.c - CSV trace reader, see trace.h.
 */
#include "trace.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TRACE_MAX_STEPS 65535u

static int parse_row(const char *line, unsigned long v[5])
{
    char *end = NULL;
    const char *p = line;
    for (int i = 0; i < 5; ++i) {
        v[i] = strtoul(p, &end, 10);
        if (end == p || v[i] > 65535ul) {
            return -1;
        }
        if (i < 4) {
            if (*end != ',') {
                return -1;
            }
            p = end + 1;
        }
    }
    /* Columns after the fifth are allowed; anything else after it is not. */
    if (*end != '\0' && *end != ',' && *end != '\n' && *end != '\r') {
        return -1;
    }
    return 0;
}

int bench_trace_load(const char *path, bench_trace_t *t)
{
    char line[512];
    FILE *f = fopen(path, "r");
    t->steps = 0;
    t->values = NULL;
    if (f == NULL) {
        fprintf(stderr, "%s: cannot open trace\n", path);
        return -1;
    }
    if (fgets(line, sizeof line, f) == NULL ||
        strncmp(line, "step,ir0,ir1,light0,light1", 26) != 0) {
        fprintf(stderr, "%s: header must start with step,ir0,ir1,light0,light1\n", path);
        fclose(f);
        return -1;
    }
    t->values = malloc(sizeof(uint16_t) * 4u * TRACE_MAX_STEPS);
    if (t->values == NULL) {
        fclose(f);
        return -1;
    }
    unsigned long n = 0;
    while (fgets(line, sizeof line, f) != NULL) {
        unsigned long v[5];
        if (line[0] == '\n' || line[0] == '\0') {
            continue;
        }
        if (n >= TRACE_MAX_STEPS || parse_row(line, v) != 0 || v[0] != n) {
            fprintf(stderr, "%s: row %lu must be 'step,ir0,ir1,light0,light1' with step = %lu "
                            "and values 0..65535\n", path, n + 1, n);
            bench_trace_free(t);
            fclose(f);
            return -1;
        }
        for (int i = 0; i < 4; ++i) {
            t->values[4u * n + (unsigned long)i] = (uint16_t)v[i + 1];
        }
        ++n;
    }
    fclose(f);
    t->steps = (uint16_t)n;
    return 0;
}

void bench_trace_free(bench_trace_t *t)
{
    free(t->values);
    t->values = NULL;
    t->steps = 0;
}
