/*
 * replay_main.c - a main() that runs a libFuzzer harness on files, for
 * replaying the regression inputs in core/fuzz/regressions/ with any C
 * compiler (gcc or clang, with AddressSanitizer and UBSan) and no libFuzzer.
 *
 * Usage: replay_<harness> FILE...  Exit 0 when every file ran to the end;
 * an invariant violation or sanitizer error aborts with a non-zero status.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int main(int argc, char **argv)
{
    int i;
    for (i = 1; i < argc; ++i) {
        FILE *fp = fopen(argv[i], "rb");
        uint8_t *buf;
        long n;
        if (fp == NULL || fseek(fp, 0, SEEK_END) != 0 || (n = ftell(fp)) < 0) {
            fprintf(stderr, "replay: cannot read %s\n", argv[i]);
            return 2;
        }
        rewind(fp);
        buf = (uint8_t *)malloc((size_t)n + 1u);
        if (buf == NULL || fread(buf, 1, (size_t)n, fp) != (size_t)n) {
            fprintf(stderr, "replay: cannot read %s\n", argv[i]);
            return 2;
        }
        fclose(fp);
        LLVMFuzzerTestOneInput(buf, (size_t)n);
        free(buf);
        printf("replay: %s ok (%ld bytes)\n", argv[i], n);
    }
    return 0;
}
