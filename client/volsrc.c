/* Volume sources (volsrc.h). */
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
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

const char *volsrc_type_name(int vtype)
{
	for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
		if (types[i].vt == vtype)
			return types[i].name;
	return "?";
}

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

int volsrc_open(volsrc *v, const char *volume, const char *raw, const char *phantom,
                size_t size, unsigned flags)
{
	memset(v, 0, sizeof *v);
	v->spacing[0] = v->spacing[1] = v->spacing[2] = 1;
	if (phantom && strcmp(phantom, "ramp") == 0) {
		v->ramp = 1;
		v->nx = v->ny = v->nz = size ? size : 64;
		v->vtype = VT_U32;
		v->vb = 4;
		return 0;
	}
	if (phantom || (volume && !raw)) {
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
		volsrc_borrow(v, vol);
		v->own = vol;
		return 0;
	}
	if (!volume)
		return cli_error("give --volume FILE (NRRD, or raw with --raw) or --phantom KIND"), -1;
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
	void *m = mmap(NULL, (size_t)want, PROT_READ, MAP_PRIVATE, fd, 0);
	close(fd);
	if (m == MAP_FAILED)
		return cli_error("%s: cannot map", volume), -1;
	v->map = m;
	v->map_len = (size_t)want;
	return 0;
}

void volsrc_close(volsrc *v)
{
	if (v->map)
		munmap((void *)v->map, v->map_len);
	v->map = NULL;
	align_volume_destroy(v->own);
	v->own = NULL;
	v->vol = NULL;
}

void volsrc_slice(const volsrc *v, size_t x, unsigned char *out)
{
	const unsigned char *src = v->map ? v->map : v->vol ? v->vol->data : NULL;
	for (size_t z = 0; z < v->nz; z++)
		for (size_t y = 0; y < v->ny; y++, out += v->vb) {
			size_t idx = x + v->nx * (y + v->ny * z);
			if (src) {
				memcpy(out, src + idx * v->vb, v->vb);
			} else {
				uint32_t val = (uint32_t)idx + 1; /* every voxel distinct */
				memcpy(out, &val, 4);
			}
		}
}
