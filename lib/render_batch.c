/*
 * The column march's scratch (render_int.h's batch), and which of its
 * builds runs: the march (render_march.c) is compiled once for each
 * instruction set the Makefile knows for the target -- on x86-64,
 * baseline, AVX2 and AVX-512 (at 256-bit vectors, for its 32 registers
 * and masks: the rows are too short for 512) -- and the best the
 * processor has is taken.  All give the same bits, which tests check by
 * forcing each in turn (align__isa_force).
 */
#include <stdatomic.h>
#include <string.h>
#include "render_int.h"

int align__batch_ok(const env *e)
{
	return !e->g->ymajor;
}

/* Rows of 4 bytes: A, A4 (4), Gu, Gy, Gm, S, W, K (4). */
static size_t batch_rows(void)
{
	return 14;
}

size_t align__batch_bytes(const env *e, size_t nv)
{
	size_t ey = (size_t)e->ey + 1;
	return 4 * nv * sizeof(double) + batch_rows() * ey * sizeof(float) +
	       nv * sizeof(int32_t);
}

void align__batch_init(batch *bt, const env *e, size_t nv, void *mem)
{
	size_t ey = (size_t)e->ey + 1;
	memset(bt, 0, sizeof *bt);
	bt->C[0] = mem;
	bt->C[1] = bt->C[0] + nv, bt->C[2] = bt->C[1] + nv, bt->T = bt->C[2] + nv;
	float *f = (float *)(void *)(bt->T + nv);
	bt->A = f, f += ey;
	bt->A4 = f, f += 4 * ey;
	bt->Gu = f, f += ey;
	bt->Gy = f, f += ey;
	bt->Gm = f, f += ey;
	bt->S = f, f += ey;
	bt->W = f, f += ey;
	for (int k = 0; k < 4; k++)
		bt->K[k] = f, f += ey;
	bt->alive = (int32_t *)(void *)f;
}

int align__isa_has(int isa)
{
	switch (isa) {
	case ALIGN__ISA_BASE:
		return 1;
#ifdef ALIGN_MARCH_X86
	case ALIGN__ISA_AVX2:
		return __builtin_cpu_supports("avx2");
	case ALIGN__ISA_AVX512:
		return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("avx512f") &&
		       __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") &&
		       __builtin_cpu_supports("avx512dq");
#endif
	default:
		return 0;
	}
}

/* The instruction set forced, or -1: the best there is.  Set between
 * frames (tests); atomic, as the renderer's threads read it. */
static atomic_int forced = -1;

int align__isa_force(int isa)
{
	int want = isa >= 0 && isa < ALIGN__ISA_N && align__isa_has(isa) ? isa : -1;
	return atomic_exchange_explicit(&forced, want, memory_order_relaxed);
}

/* The instruction set the march runs now. */
static int isa_now(void)
{
	int isa = atomic_load_explicit(&forced, memory_order_relaxed);
	if (isa < 0)
		for (isa = ALIGN__ISA_N - 1; isa > 0 && !align__isa_has(isa); isa--)
			;
	return isa;
}

const char *align_render_isa(void)
{
	static const char *const names[ALIGN__ISA_N] = {"baseline", "avx2", "avx512"};
	return names[isa_now()];
}

void align__march_column(const env *e, const ray *r, float *col, align_render_stats *st)
{
	switch (isa_now()) {
#ifdef ALIGN_MARCH_X86
	case ALIGN__ISA_AVX512: align__march_avx512(e, r, col, st); break;
	case ALIGN__ISA_AVX2: align__march_avx2(e, r, col, st); break;
#endif
	default: align__march_base(e, r, col, st); break;
	}
}
