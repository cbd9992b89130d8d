/*
 * Shared by the fuzz targets (tests/fuzz/fuzz_*.c).  Each target is built
 * twice: with clang -fsanitize=fuzzer for `make fuzz`, and with replay.c's
 * main() as a plain program that `make test` and `make check` run over the
 * committed corpora and regression inputs.
 */
#ifndef ALIGN_FUZZ_H
#define ALIGN_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/*
 * A broken promise that is not a crash (a wrong result, an output touched
 * on error): abort, so that libFuzzer saves the input and the replay
 * driver fails, exactly as for a sanitizer report.
 */
#define FUZZ_CHECK(cond)                                                     \
	do {                                                                 \
		if (!(cond)) {                                               \
			fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, \
			        __LINE__, #cond);                            \
			abort();                                             \
		}                                                            \
	} while (0)

#endif
