/* Scene files and the settings they share with the command line. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "frameout.h"
#include "scene.h"
#include "tfjson.h"
#include "volsrc.h"

/* Every setting, once: a scene file's keys are the options --KEY of render
 * (scene.h). */
#define SCENE_KEYS(X) \
	X(VOLUME, "volume", 0) \
	X(TF, "tf", 0) \
	X(ANGLES, "angles", 0) \
	X(OUT, "out", 0) \
	X(RAW, "raw", 0) \
	X(MAX_VOLUME, "max-volume", 0) \
	X(SPACING, "spacing", 0) \
	X(SAMPLING, "sampling", SCENE_RENDER) \
	X(SAMPLES, "samples", SCENE_RENDER) \
	X(CLASSIFY, "classify", SCENE_RENDER) \
	X(MODE, "mode", SCENE_RENDER) \
	X(ERT, "ert", SCENE_RENDER) \
	X(OPACITY_UNIT, "opacity-unit", SCENE_RENDER) \
	X(SKIP, "skip", SCENE_RENDER) \
	X(LIGHT, "light", SCENE_RENDER) \
	X(SHADING, "shading", SCENE_RENDER) \
	X(CROP, "crop", 0) \
	X(CROP_WORLD, "crop-world", 0) \
	X(CLIP, "clip", 0) \
	X(CLIP_VIEW, "clip-view", 0) \
	X(BACKGROUND, "background", 0) \
	X(SIZE, "size", 0) \
	X(ZOOM, "zoom", 0) \
	X(NODES, "nodes", 0) \
	X(PARTITION, "partition", 0) \
	X(EXR_COMPRESSION, "exr-compression", 0) \
	X(HALF, "half", SCENE_SWITCH)

enum {
#define KEY_ENUM(id, name, flags) K_##id,
	SCENE_KEYS(KEY_ENUM)
#undef KEY_ENUM
};

const scene_key scene_keys[] = {
#define KEY_ENTRY(id, name, flags) {name, flags},
	SCENE_KEYS(KEY_ENTRY)
#undef KEY_ENTRY
	{NULL, 0},
};

static int key_index(const char *key)
{
	for (int i = 0; scene_keys[i].name; i++)
		if (strcmp(scene_keys[i].name, key) == 0)
			return i;
	return -1;
}

size_t scene_options(struct option *t, size_t n, size_t cap, unsigned mask, int base)
{
	for (int i = 0; scene_keys[i].name && n + 1 < cap; i++)
		if ((scene_keys[i].flags & mask) == mask) {
			struct option o = {scene_keys[i].name, scene_keys[i].flags & SCENE_SWITCH ?
			                   no_argument : required_argument, NULL, base + i};
			t[n++] = o;
		}
	memset(&t[n], 0, sizeof t[n]);
	return n;
}

void scene_defaults(scene *s)
{
	memset(s, 0, sizeof *s);
	align_render_opts_default(&s->opts);
	s->zoom = 1;
	s->nodes = 1;
	s->partition = ALIGN_PART_SLAB;
	s->exr_compression = FRAMEOUT_EXR_DEFAULT;
	s->max_volume = VOLSRC_MAX_VOLUME;
	s->pause = 0.1;
	strcpy(s->angles, "-");
}

static int pick(const char *v, const char *const *names, int *out)
{
	for (int i = 0; names[i]; i++)
		if (strcmp(v, names[i]) == 0) {
			*out = i;
			return 0;
		}
	return -1;
}

static int path_set(char *dst, size_t len, const char *v, const char *base)
{
	int n = (base && *base && v[0] != '/' && strcmp(v, "-") != 0 && strncmp(v, "phantom:", 8) != 0)
	        ? snprintf(dst, len, "%s/%s", base, v) : snprintf(dst, len, "%s", v);
	return n < 0 || (size_t)n >= len ? -1 : 0;
}

int scene_set(scene *s, const char *key, const char *v, const char *base, char *msg, size_t ml)
{
	static const char *const sampling[] = {"nearest", "bilinear", "trilinear", NULL};
	static const char *const classify[] = {"post", "pre", NULL};
	static const char *const mode[] = {"composite", "mip", NULL};
	static const char *const part[] = {"slab", "cyclic", NULL};
	static const char *const onoff[] = {"off", "on", NULL};
	double d[4];
	int i, c, k = key_index(key);
#define BAD(...) do { snprintf(msg, ml, __VA_ARGS__); return -1; } while (0)
	if (!v)
		BAD("%s needs a value", key);
	if (k == K_VOLUME) {
		if (path_set(s->volume, sizeof s->volume, v, base))
			BAD("volume path too long");
	} else if (k == K_TF) {
		if (path_set(s->tf, sizeof s->tf, v, base))
			BAD("tf path too long");
	} else if (k == K_ANGLES) {
		if (path_set(s->angles, sizeof s->angles, v, base))
			BAD("angles path too long");
	} else if (k == K_OUT) {
		if (path_set(s->out, sizeof s->out, v, base))
			BAD("out path too long");
		if (frameout_kind(s->out, msg, ml) < 0)
			return -1;
	} else if (k == K_RAW) {
		char t[16], why[160];
		if (cli_parse_raw(v, s->raw_dims, t, &s->raw_big, why, sizeof why))
			BAD("raw '%s': %s", v, why);
		if (align_type_parse(t, &s->raw_type))
			BAD("raw '%s': type '%s' is not u8, u16, i16 or f32", v, t);
	} else if (k == K_MAX_VOLUME) {
		if (align__parse_bytes(v, &s->max_volume) || !s->max_volume)
			BAD("max-volume '%s': want bytes, with a K, M or G suffix or none", v);
	} else if (k == K_SPACING) {
		if (cli_parse_reals(v, d, 3) != 3 || !(d[0] > 0 && d[1] > 0 && d[2] > 0))
			BAD("spacing '%s': want three positive numbers", v);
		memcpy(s->spacing, d, sizeof s->spacing);
	} else if (k == K_SAMPLING) {
		if (pick(v, sampling, &s->opts.sampling))
			BAD("sampling '%s': want nearest, bilinear or trilinear", v);
	} else if (k == K_SAMPLES) {
		if (cli_parse_reals(v, d, 1) != 1 || d[0] < 1 || d[0] > ALIGN_MAX_SAMPLES || d[0] != floor(d[0]))
			BAD("samples '%s': want a whole number from 1 to %d", v, ALIGN_MAX_SAMPLES);
		s->opts.samples = (unsigned)d[0];
	} else if (k == K_CLASSIFY) {
		if (pick(v, classify, &s->opts.classify))
			BAD("classify '%s': want pre or post", v);
	} else if (k == K_MODE) {
		if (pick(v, mode, &s->opts.mode))
			BAD("mode '%s': want composite or mip", v);
	} else if (k == K_ERT) {
		if (cli_parse_reals(v, d, 1) != 1 || d[0] < 0 || d[0] > 1)
			BAD("ert '%s': want an opacity in [0, 1] (0 turns it off)", v);
		s->opts.ert = d[0];
	} else if (k == K_OPACITY_UNIT) {
		if (cli_parse_reals(v, d, 1) != 1 || !(d[0] > 0))
			BAD("opacity-unit '%s': want a positive world length", v);
		s->opts.opacity_unit = d[0];
	} else if (k == K_SKIP) {
		if (pick(v, onoff, &s->opts.skip_empty))
			BAD("skip '%s': want on or off", v);
	} else if (k == K_LIGHT) {
		if (cli_parse_reals(v, d, 3) != 3 || (d[0] == 0 && d[1] == 0 && d[2] == 0))
			BAD("light '%s': want a direction X,Y,Z, not zero", v);
		if (s->opts.nlights == ALIGN_MAX_LIGHTS)
			BAD("at most %d lights", ALIGN_MAX_LIGHTS);
		memcpy(s->opts.light[s->opts.nlights++], d, 3 * sizeof *d);
	} else if (k == K_SHADING) {
		if (cli_parse_reals(v, d, 4) != 4)
			BAD("shading '%s': want ambient diffuse specular shininess", v);
		/* What align_render_pad() takes: VTK's [0, 1], and a power. */
		for (i = 0; i < 3; i++)
			if (!(d[i] >= 0 && d[i] <= 1))
				BAD("shading '%s': ambient, diffuse and specular are each in [0, 1]", v);
		if (!(d[3] >= 0 && d[3] <= ALIGN_MAX_SHININESS))
			BAD("shading '%s': shininess is in [0, %g]", v, ALIGN_MAX_SHININESS);
		s->opts.ambient = d[0], s->opts.diffuse = d[1], s->opts.specular = d[2];
		s->opts.shininess = d[3];
	} else if (k == K_CROP || k == K_CROP_WORLD) {
		double b[6];
		s->opts.crop = 0;
		if (strcmp(v, "off") == 0)
			return 0;
		if (cli_parse_reals(v, b, 6) != 6)
			BAD("%s '%s': want six finite numbers X0,X1,Y0,Y1,Z0,Z1, or off", key, v);
		if (!(b[0] <= b[1] && b[2] <= b[3] && b[4] <= b[5]))
			BAD("%s '%s': want X0 <= X1, Y0 <= Y1 and Z0 <= Z1", key, v);
		for (int j = 0; j < 6 && k == K_CROP; j++)
			if (b[j] != floor(b[j]))
				BAD("crop '%s': %g is not a voxel index (--crop-world takes world "
				    "coordinates)", v, b[j]);
		s->opts.crop = 1;
		s->crop_world = k == K_CROP_WORLD;
		memcpy(s->crop_world ? s->crop_wbox : s->opts.crop_box, b, sizeof b);
	} else if (k == K_CLIP) {
		double p[4];
		if (strcmp(v, "off") == 0) {
			s->nclips = 0;
			return 0;
		}
		if (cli_parse_reals(v, p, 4) != 4 || (p[0] == 0 && p[1] == 0 && p[2] == 0))
			BAD("clip '%s': want NX,NY,NZ,D (keep NX x + NY y + NZ z <= D), the normal not "
			    "zero, or off", v);
		if (s->nclips == ALIGN_MAX_CLIPS)
			BAD("at most %d clip planes", ALIGN_MAX_CLIPS);
		memcpy(s->clip[s->nclips++], p, sizeof p);
	} else if (k == K_CLIP_VIEW) {
		s->opts.clip_view = 0;
		if (strcmp(v, "off") == 0)
			return 0;
		if (cli_parse_reals(v, d, 1) != 1)
			BAD("clip-view '%s': want a depth D (world units from the centre along the "
			    "view), or off", v);
		s->opts.clip_view = 1;
		s->opts.clip_depth = d[0];
	} else if (k == K_BACKGROUND) {
		if (cli_parse_reals(v, d, 3) != 3)
			BAD("background '%s': want R G B in [0, 1]", v);
		for (i = 0; i < 3; i++) {
			if (d[i] < 0 || d[i] > 1)
				BAD("background '%s': want R G B in [0, 1]", v);
			s->background[i] = (float)d[i];
		}
	} else if (k == K_SIZE) {
		size_t w, h;
		if (cli_parse_wxh(v, &w, &h) || !w || !h || w > ALIGN_FRAME_MAX_SIDE ||
		    h > ALIGN_FRAME_MAX_SIDE)
			BAD("size '%s': want WxH, each 1..%zu", v, (size_t)ALIGN_FRAME_MAX_SIDE);
		s->w = w, s->h = h;
	} else if (k == K_ZOOM) {
		if (cli_parse_reals(v, d, 1) != 1 || !(d[0] > 0))
			BAD("zoom '%s': want a positive number", v);
		s->zoom = d[0];
	} else if (k == K_NODES) {
		if (cli_parse_reals(v, d, 1) != 1 || d[0] < 1 || d[0] > 4096 || d[0] != floor(d[0]))
			BAD("nodes '%s': want a whole number from 1 to 4096", v);
		s->nodes = (unsigned)d[0];
	} else if (k == K_PARTITION) {
		if (pick(v, part, &s->partition))
			BAD("partition '%s': want slab or cyclic", v);
	} else if (k == K_EXR_COMPRESSION) {
		if ((s->exr_compression = frameout_compression(v)) < 0)
			BAD("exr-compression '%s': want none, rle, zips, zip or piz", v);
	} else if (k == K_HALF) {
		if (pick(v, onoff, &c))
			BAD("half '%s': want on or off", v);
		s->half = c;
	} else {
		BAD("unknown setting '%s'", key);
	}
#undef BAD
	return 0;
}

void scene_print_stats(FILE *f, unsigned long i, const align_view_angles *v,
                       const char *quality, const align_frame_stats *st, double total_s)
{
	fprintf(f, "frame %lu%s%s yaw %g pitch %g roll %g: align %.3f ms (%llu bytes, %llu rounds) "
	        "render %.3f ms (%llu samples, %llu skipped) warp %.3f ms total %.3f ms\n",
	        i, quality ? " " : "", quality ? quality : "", v->yaw, v->pitch, v->roll,
	        st->align_s * 1e3,
	        (unsigned long long)st->shift.bytes_moved, (unsigned long long)st->shift.ring_rounds,
	        st->render_s * 1e3, (unsigned long long)st->render.samples,
	        (unsigned long long)st->render.skipped, st->warp_s * 1e3, total_s * 1e3);
}

int scene_read(scene *s, const char *path)
{
	const char *kind = cli_not_regular(path);
	if (kind) {
		cli_error("%s is %s, not a regular file", path, kind);
		return -1;
	}
	FILE *f = fopen(path, "r");
	if (!f) {
		cli_error("%s: %s", path, strerror(errno));
		return -1;
	}
	char base[1024];
	snprintf(base, sizeof base, "%s", path);
	char *slash = strrchr(base, '/');
	if (slash)
		*slash = 0;
	else
		strcpy(base, ".");
	char line[4096];
	unsigned no = 0;
	size_t len;
	int rc = 0, more;
	while (rc == 0 && (more = cli_read_line(f, line, sizeof line, &len)) != 0) {
		no++;
		if (more < 0) {
			cli_error("%s:%u: line longer than %zu bytes", path, no, sizeof line - 2);
			rc = -1;
			break;
		}
		/* The text below ends at the first NUL: one inside is no setting. */
		if (memchr(line, 0, len)) {
			cli_error("%s:%u: a NUL byte in the line (a binary file?)", path, no);
			rc = -1;
			break;
		}
		char *h = strchr(line, '#');
		if (h)
			*h = 0;
		char *k = line;
		while (isspace((unsigned char)*k))
			k++;
		if (!*k)
			continue;
		char *v = k;
		while (*v && !isspace((unsigned char)*v))
			v++;
		if (*v)
			*v++ = 0;
		while (isspace((unsigned char)*v))
			v++;
		char *e = v + strlen(v);
		while (e > v && isspace((unsigned char)e[-1]))
			*--e = 0;
		char msg[256];
		if (scene_set(s, k, *v ? v : NULL, base, msg, sizeof msg)) {
			cli_error("%s:%u: %s", path, no, msg);
			rc = -1;
		}
	}
	if (rc == 0 && ferror(f)) {
		cli_error("%s: read error", path);
		rc = -1;
	}
	fclose(f);
	return rc;
}

const char *scene_cut_world(const scene *s)
{
	return s->nclips ? "--clip" : s->opts.crop && s->crop_world ? "--crop-world" : NULL;
}

/* Does the cut keep nothing of v?  Only what is plain to see: a crop box
 * past the volume, or one plane with every corner of the kept box outside
 * it (planes that cut everything away only together are not found). */
static int cut_empty(const align_render_opts *o, const align_volume *v)
{
	double box[6] = {0, (double)v->nx - 1, 0, (double)v->ny - 1, 0, (double)v->nz - 1};
	for (int a = 0; a < 3 && o->crop; a++) {
		box[2 * a] = fmax(box[2 * a], o->crop_box[2 * a]);
		box[2 * a + 1] = fmin(box[2 * a + 1], o->crop_box[2 * a + 1]);
		if (box[2 * a] > box[2 * a + 1])
			return 1;
	}
	for (unsigned i = 0; i < o->nclips; i++) {
		const double *c = o->clip[i];
		int kept = 0;
		for (int k = 0; k < 8 && !kept; k++)
			kept = c[0] * box[k & 1] + c[1] * box[2 + (k >> 1 & 1)] +
			               c[2] * box[4 + (k >> 2)] <= c[3];
		if (!kept)
			return 1;
	}
	return 0;
}

int scene_cut(scene *s, const align_volume *v)
{
	if (!v && scene_cut_world(s)) {
		cli_error("%s is in world coordinates, which need the volume's origin and spacing: "
		          "give --volume (or crop in voxels with --crop)", scene_cut_world(s));
		return -1;
	}
	if (s->opts.crop && s->crop_world &&
	    align_crop_from_world(v, s->crop_wbox, s->opts.crop_box)) {
		cli_error("--crop-world: the box is beyond what the volume's voxel coordinates hold");
		return -1;
	}
	s->opts.nclips = s->nclips;
	for (unsigned i = 0; i < s->nclips; i++)
		if (align_clip_from_world(v, s->clip[i], s->opts.clip[i])) {
			cli_error("--clip %u: the plane is beyond what the volume's voxel coordinates hold",
			          i + 1);
			return -1;
		}
	if (v && cut_empty(&s->opts, v))
		cli_note("the cut leaves nothing of the volume: frames are empty");
	return 0;
}

align_volume *scene_load_volume(const scene *s)
{
	align_volume *v = NULL;
	const char *p = s->volume;
	size_t plen = strlen(p);
	if (!*p) {
		cli_error("no volume: give --volume FILE or a scene with 'volume'");
		return NULL;
	}
	volsrc_set_limit(s->max_volume);
	if (plen > 4 && strcmp(p + plen - 4, ".raw") == 0) {
		if (!s->raw_type) {
			cli_error("%s: a raw volume needs --raw NX,NY,NZ,TYPE", p);
			return NULL;
		}
		if (volsrc_check_size(p, s->raw_dims[0], s->raw_dims[1], s->raw_dims[2],
		                      align_type_size(s->raw_type)))
			return NULL;
		align_error err = {0, ""};
		int rc = align_raw_read(p, s->raw_dims[0], s->raw_dims[1], s->raw_dims[2],
		                        s->raw_type, s->raw_big, &v, &err);
		if (rc) {
			cli_error("%s: %s", p, err.msg[0] ? err.msg : align_strerror(rc));
			return NULL;
		}
	} else if (!(v = volsrc_read(p, s->read_flags))) {
		return NULL;
	}
	if (s->spacing[0] > 0)
		v->sx = s->spacing[0], v->sy = s->spacing[1], v->sz = s->spacing[2];
	return v;
}

align_tf *scene_load_tf(const scene *s, const align_volume *v)
{
	align_tf *tf = NULL;
	align_error err = {0, ""};
	int rc;
	if (s->tf[0] && tfjson_is_json(s->tf)) {
		char note[512];
		if ((rc = tfjson_read(s->tf, &tf, note, sizeof note, &err)) == 0 && note[0])
			fprintf(stderr, "alignctl: note: %s\n", note);
		if (rc) /* err names the file */
			return cli_error("%s", err.msg), NULL;
	} else if (s->tf[0]) {
		rc = align_tf_read(s->tf, &tf, &err);
	} else {
		double lo, hi;
		rc = align_volume_range(v, &lo, &hi);
		if (rc == ALIGN_ERANGE)
			return cli_error("%s has no finite value (all NaN or infinite) to spread the "
			                 "default transfer function over: give --tf", s->volume), NULL;
		if (rc == 0)
			rc = align_tf_ramp(&tf, lo, hi);
	}
	if (rc) { /* align_tf_read's messages name the file already */
		if (s->tf[0] && err.msg[0])
			cli_error("%s", err.msg);
		else
			cli_error("%s: %s", s->tf[0] ? s->tf : "default transfer function",
			          err.msg[0] ? err.msg : align_strerror(rc));
		return NULL;
	}
	return tf;
}
