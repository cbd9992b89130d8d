/* Volume sources (volsrc.h). */
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "cli.h"
#include "volfmt.h"
#include "volsrc.h"

static const struct { const char *name; int vt; size_t vb; } types[] = {
	{"u8", VT_U8, 1}, {"u16", VT_U16, 2}, {"i16", VT_I16, 2}, {"f32", VT_F32, 4},
	{"u32", VT_U32, 4},
};

static size_t max_volume = VOLSRC_MAX_VOLUME;

void volsrc_set_limit(size_t max_bytes)
{
	max_volume = max_bytes;
}

int volsrc_check_size(const char *what, size_t nx, size_t ny, size_t nz, size_t vb)
{
	/* Each factor below 2^31: no step can wrap. */
	uint64_t voxels = (uint64_t)nx * ny;
	if (nx >> 31 || ny >> 31 || nz >> 31 || vb > 8 || voxels > max_volume ||
	    voxels * nz > max_volume || voxels * nz * vb > max_volume)
		return cli_error("%s: %zux%zux%zu voxels of %zu bytes exceed the limit of %zu bytes "
		                 "(--max-volume)", what, nx, ny, nz, vb, max_volume), -1;
	return 0;
}

int volsrc_check_torus(const char *what, size_t nx, size_t ny, size_t nz, size_t vb,
                       unsigned nodes, int partition)
{
	align_layout_desc d = {nx, ny, nz, vb, nodes, partition, 0};
	align_layout *l;
	if (align_layout_create(&l, &d) != 0)
		return 0; /* set-up names what is wrong with these */
	size_t side = align_layout_side(l);
	align_layout_destroy(l);
	/* Each factor below 2^31 (volsrc_check_size): a product at a time. */
	uint64_t row = (uint64_t)side * ny * vb;
	if (row <= max_volume && row <= max_volume / side)
		return 0;
	return cli_error("%s: %zux%zux%zu is stored as a %zux%zu torus of %zu-voxel cells, "
	                 "%.4g bytes (its side at least the larger of x and z): more than the "
	                 "limit of %zu bytes (--max-volume)", what, nx, ny, nz, side, side, ny,
	                 (double)row * (double)side, max_volume), -1;
}

const char *volsrc_type_name(int vtype)
{
	for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
		if (types[i].vt == vtype)
			return types[i].name;
	return "?";
}

const char volsrc_missing[] =
	"give --volume FILE (NRRD .nrrd/.nhdr, NIfTI .nii/.nii.gz, raw with --raw "
	"NX,NY,NZ,TYPE, or phantom:KIND:N) or --phantom KIND|ramp";

enum { O_ORIENT = VOLSRC_OPT, O_VOLUME, O_RAW, O_PHANTOM, O_SIZE, O_MAX };

const struct option volsrc_options[] = {
	{"ignore-orientation", no_argument, NULL, O_ORIENT},
	{"volume", required_argument, NULL, O_VOLUME}, {"raw", required_argument, NULL, O_RAW},
	{"phantom", required_argument, NULL, O_PHANTOM}, {"size", required_argument, NULL, O_SIZE},
	{"max-volume", required_argument, NULL, O_MAX}, {NULL, 0, NULL, 0},
};

int volsrc_option(int c, const char *v, const char **volume, const char **raw,
                  const char **phantom, size_t *size, unsigned *flags)
{
	size_t m;
	switch (c) {
	case O_ORIENT: *flags |= ALIGN_IGNORE_ORIENTATION; return 1;
	case O_VOLUME: *volume = v; return 1;
	case O_RAW: *raw = v; return 1;
	case O_PHANTOM: *phantom = v; return 1;
	case O_MAX:
		if (align__parse_bytes(v, &m) || m == 0)
			return cli_usage(NULL, "--max-volume: want bytes (K, M or G suffix), not '%s'", v),
			       -1;
		volsrc_set_limit(m);
		return 1;
	case O_SIZE:
		if (cli_parse_size(v, size) || *size == 0 || *size > 4096)
			return cli_usage(NULL, "--size: want 1..4096, not '%s'", v), -1;
		return 1;
	default: return 0;
	}
}

align_volume *volsrc_read(const char *spec, unsigned flags)
{
	const align_nrrd_opts opts = {flags, volfmt_bunzip, NULL, max_volume};
	align_volume *v = NULL;
	align_error err = {0, ""};
	int rc;
	if (strncmp(spec, "phantom:", 8) == 0) {
		char kind[64];
		const char *colon = strchr(spec + 8, ':');
		size_t n = 0;
		if (!colon || colon == spec + 8 || (size_t)(colon - spec - 8) >= sizeof kind ||
		    cli_parse_size(colon + 1, &n)) {
			cli_error("volume '%s': want phantom:KIND:N", spec);
			return NULL;
		}
		memcpy(kind, spec + 8, (size_t)(colon - spec - 8));
		kind[colon - spec - 8] = '\0';
		if (volsrc_check_size(spec, n, n, n, 1))
			return NULL;
		rc = align_phantom(&v, kind, n, &err);
	} else if (volfmt_is_nifti(spec)) {
		rc = volfmt_read_nifti(spec, flags, max_volume, &v, &err);
	} else {
		rc = align_nrrd_read_opts(spec, &opts, &v, &err);
	}
	if (rc) {
		cli_error("%s: %s%s", spec, err.msg[0] ? err.msg : align_strerror(rc),
		          rc == ALIGN_ELIMIT ? " (--max-volume)" : "");
		return NULL;
	}
	if (err.msg[0]) /* what the reader converted or dropped */
		cli_note("%s: %s", spec, err.msg);
	return v;
}

void volsrc_borrow(volsrc *v, const align_volume *vol)
{
	memset(v, 0, sizeof *v);
	v->fd = -1;
	v->vol = vol;
	v->nx = vol->nx;
	v->ny = vol->ny;
	v->nz = vol->nz;
	v->vtype = vol->type;
	v->vb = align_type_size(vol->type);
	v->spacing[0] = vol->sx;
	v->spacing[1] = vol->sy;
	v->spacing[2] = vol->sz;
}

/* A NRRD file plane by plane when it streams: 1; 0 when it does not (why
 * in *why); -1 after printing an error. */
static int open_stream(volsrc *v, const char *path, unsigned flags, char *why, size_t len)
{
	const align_nrrd_opts opts = {flags, volfmt_bunzip, NULL, 0};
	align_volume info;
	align_error err = {0, ""};
	int rc = align_nrrd_stream_open(&v->nrrd, path, &opts, &info, &err);
	if (rc == ALIGN_EUNSUPPORTED) {
		snprintf(why, len, "%s", err.msg);
		return 0;
	}
	if (rc)
		return cli_error("%s: %s", path, err.msg[0] ? err.msg : align_strerror(rc)), -1;
	if (err.msg[0])
		cli_note("%s: %s", path, err.msg);
	v->name = path;
	v->nx = info.nx;
	v->ny = info.ny;
	v->nz = info.nz;
	v->vtype = info.type;
	v->vb = align_type_size(info.type);
	v->spacing[0] = info.sx;
	v->spacing[1] = info.sy;
	v->spacing[2] = info.sz;
	return 1;
}

static int open_raw(volsrc *v, const char *volume, const char *raw)
{
	char t[16], why[160];
	size_t dims[3];
	int big;
	if (cli_parse_raw(raw, dims, t, &big, why, sizeof why))
		return cli_error("--raw '%s': %s", raw, why), -1;
	if (big)
		return cli_error("--raw '%s': big-endian raw volumes are read by render, not sent", raw), -1;
	size_t a = dims[0], b = dims[1], c = dims[2];
	for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
		if (strcmp(t, types[i].name) == 0) {
			v->vtype = types[i].vt;
			v->vb = types[i].vb;
		}
	if (!v->vb)
		return cli_error("--raw: unknown type '%s' (u8, u16, i16, f32, u32)", t), -1;
	v->nx = a;
	v->ny = b;
	v->nz = c;
	/* Each below 2^31: a*b cannot wrap, and the rest is checked. */
	uint64_t ab = (uint64_t)a * b;
	uint64_t want = ab > UINT64_MAX / c / v->vb ? UINT64_MAX : ab * c * v->vb;
	const char *kind = cli_not_regular(volume);
	if (kind)
		return cli_error("%s is %s, not a regular file", volume, kind), -1;
	int fd = open(volume, O_RDONLY | O_NONBLOCK);
	struct stat st;
	if (fd < 0 || fstat(fd, &st) != 0) {
		if (fd >= 0)
			close(fd);
		return cli_error("%s: cannot open", volume), -1;
	}
	if ((uint64_t)st.st_size != want) {
		close(fd);
		return cli_error("%s: %lld bytes, but %zux%zux%zu %s needs %llu", volume,
		                 (long long)st.st_size, a, b, c, t, (unsigned long long)want), -1;
	}
	v->fd = fd;
	v->name = volume;
	return 0;
}

int volsrc_open(volsrc *v, const char *volume, const char *raw, const char *phantom,
                size_t size, unsigned flags)
{
	memset(v, 0, sizeof *v);
	v->fd = -1;
	v->spacing[0] = v->spacing[1] = v->spacing[2] = 1;
	if (phantom && strcmp(phantom, "ramp") == 0) {
		v->ramp = 1;
		v->nx = v->ny = v->nz = size ? size : 64;
		v->vtype = VT_U32;
		v->vb = 4;
		return 0;
	}
	if (!volume && !phantom)
		return cli_error("%s", volsrc_missing), -1;
	if (volume && raw)
		return open_raw(v, volume, raw);
	char why[sizeof ((align_error *)0)->msg] = "";
	if (volume && strncmp(volume, "phantom:", 8) != 0 && !volfmt_is_nifti(volume)) {
		int k = open_stream(v, volume, flags, why, sizeof why);
		if (k)
			return k > 0 ? 0 : -1;
	}
	align_volume *vol;
	if (phantom) {
		char spec[128];
		snprintf(spec, sizeof spec, "phantom:%s:%zu", phantom, size ? size : 64);
		vol = volsrc_read(spec, flags);
	} else {
		vol = volsrc_read(volume, flags);
	}
	if (!vol)
		return -1;
	if (why[0])
		cli_note("%s: read whole (--max-volume): %s", volume, why);
	volsrc_borrow(v, vol);
	v->own = vol;
	return 0;
}

void volsrc_close(volsrc *v)
{
	if (v->fd >= 0)
		close(v->fd);
	v->fd = -1;
	align_nrrd_stream_close(v->nrrd);
	v->nrrd = NULL;
	align_volume_destroy(v->own);
	v->own = NULL;
	v->vol = NULL;
}

/* Planes z0 .. z0+k-1 of a source not in memory into w. */
static int read_window(volsrc *v, size_t z0, size_t k, unsigned char *w)
{
	size_t plane = v->nx * v->ny * v->vb, bytes = k * plane;
	if (v->ramp) {
		for (size_t i = 0, idx = z0 * v->nx * v->ny; i < k * v->nx * v->ny; i++, idx++) {
			uint32_t val = (uint32_t)idx + 1; /* every voxel distinct */
			memcpy(w + 4 * i, &val, 4);
		}
		return 0;
	}
	if (v->nrrd) {
		align_error err = {0, ""};
		int rc = align_nrrd_stream_read(v->nrrd, w, k, &err);
		if (rc)
			return cli_error("%s: %s", v->name, err.msg[0] ? err.msg : align_strerror(rc)), -1;
		if (err.msg[0])
			cli_note("%s: %s", v->name, err.msg);
		return 0;
	}
	for (size_t done = 0; done < bytes;) {
		ssize_t r = pread(v->fd, w + done, bytes - done, (off_t)(z0 * plane + done));
		if (r < 0 && errno == EINTR)
			continue;
		if (r <= 0)
			return cli_error("%s: %s", v->name, r < 0 ? strerror(errno) : "shorter than it was"),
			       -1;
		done += (size_t)r;
	}
	return 0;
}

/* Rows r of the window (nx voxels each) -> x-slices xb .. xb+nb-1 of it,
 * R rows each: out[j][r] = w[r][xb + j].  The window is read a cache line
 * of x at a time, not once per x. */
#define TRANSPOSE(T)                                                           \
	do {                                                                       \
		const T *src = (const T *)(const void *)w + xb;                        \
		T *dst = (T *)(void *)out;                                             \
		for (size_t r = 0; r < R; r++, src += nx)                              \
			for (size_t j = 0; j < nb; j++)                                    \
				dst[j * R + r] = src[j];                                       \
	} while (0)
static void transpose(const unsigned char *w, size_t nx, size_t R, size_t xb, size_t nb,
                      size_t vb, unsigned char *out)
{
	switch (vb) {
	case 1: TRANSPOSE(uint8_t); break;
	case 2: TRANSPOSE(uint16_t); break;
	case 4: TRANSPOSE(uint32_t); break;
	default: TRANSPOSE(uint64_t); break;
	}
}

int volsrc_pieces(volsrc *v, size_t window, size_t piece, volsrc_piece_fn *fn, void *ctx)
{
	size_t row = v->ny * v->vb, plane = v->nx * row;
	size_t k = window / plane;
	if (k > piece / row)
		k = piece / row;
	k = k < 1 ? 1 : k > v->nz ? v->nz : k;
	/* x-slices a block, as many as 4 MiB of pieces hold (up to 64). */
	size_t xb_max = ((size_t)4 << 20) / (k * row);
	xb_max = xb_max < 1 ? 1 : xb_max > 64 ? 64 : xb_max;
	unsigned char *win = v->vol ? NULL : malloc(k * plane);
	unsigned char *out = malloc(xb_max * k * row);
	int rc = 0;
	if ((!v->vol && !win) || !out) {
		cli_error("out of memory for a window of %zu bytes", k * plane);
		rc = -1;
	}
	for (size_t z0 = 0; rc == 0 && z0 < v->nz; z0 += k) {
		size_t kk = k < v->nz - z0 ? k : v->nz - z0;
		const unsigned char *w = v->vol ? (const unsigned char *)v->vol->data + z0 * plane : win;
		if (!v->vol && read_window(v, z0, kk, win)) {
			rc = -1;
			break;
		}
		for (size_t xb = 0; rc == 0 && xb < v->nx; xb += xb_max) {
			size_t nb = xb_max < v->nx - xb ? xb_max : v->nx - xb;
			transpose(w, v->nx, kk * v->ny, xb, nb, v->vb, out);
			for (size_t j = 0; rc == 0 && j < nb; j++)
				rc = fn(ctx, xb + j, z0, kk, out + j * kk * row, kk * row);
		}
	}
	free(win);
	free(out);
	return rc;
}
