/*
 * Scenes: everything a render needs, from a scene file (conf/example.scene
 * documents the format), overridden by command-line options.
 */
#ifndef ALIGNCTL_SCENE_H
#define ALIGNCTL_SCENE_H

#include <getopt.h>
#include "align.h"

typedef struct scene {
	char volume[1024];        /* FILE.nrrd, FILE.raw (with raw_*), or phantom:KIND:N */
	size_t raw_dims[3];
	int raw_type, raw_big;
	size_t max_volume;        /* bytes a volume read may take (--max-volume) */
	double spacing[3];        /* 0: from the volume */
	char tf[1024];            /* "" : a ramp over the volume's range */
	char angles[1024];        /* FILE or "-" */
	char out[1024];           /* "-" or PATTERN with one %d, .exr, .png or .ppm (frameout.h) */
	align_render_opts opts;
	int lights_set;           /* a --light replaces the scene's lights */
	/* Cutting away as given: a crop in voxels goes straight into opts, one
	 * in world coordinates and the clip planes (world) wait for the
	 * volume's origin and spacing (scene_cut).  clip-view is in opts. */
	int crop_world;
	double crop_wbox[6];
	unsigned nclips;
	double clip[ALIGN_MAX_CLIPS][4];
	int clips_set;            /* a --clip replaces the scene's planes */
	float background[3];      /* linear, behind the 8-bit outputs */
	size_t w, h;              /* 0: the default size */
	double zoom;
	unsigned nodes;
	int partition;
	int half;
	int exr_compression;      /* ALIGN_EXR_* (frameout.h) */
	int stats;
	unsigned read_flags;      /* ALIGN_IGNORE_ORIENTATION */
	int interactive;          /* render --interactive: previews, then full frames */
	double pause;             /* --pause: seconds without a view that end a motion */
} scene;

void scene_defaults(scene *s);
/* Read a scene file; paths in it are relative to its directory.  0, or -1
 * after printing an error naming the file and line. */
int scene_read(scene *s, const char *path);
/* Apply one "key value..." setting (a scene line, or an option); 0 or -1
 * with a message in msg.  base: directory for relative paths, or NULL. */
int scene_set(scene *s, const char *key, const char *value, const char *base,
              char *msg, size_t msglen);

/* The settings, one list (scene.c): each a scene file's key and render's
 * option --KEY.  SCENE_RENDER: a render option (sampling, samples, ...),
 * which decides a layout's pads (submit and align take these too);
 * SCENE_SWITCH: on the command line a switch meaning "on" (--half). */
enum { SCENE_RENDER = 1, SCENE_SWITCH = 2 };
typedef struct scene_key {
	const char *name;
	unsigned flags;
} scene_key;
extern const scene_key scene_keys[]; /* up to a {NULL} name */
/* Append the keys whose flags hold all of mask to t as getopt_long
 * options (cli_opt_add's t, n and cap), key i with val base + i; the new
 * count. */
size_t scene_options(struct option *t, size_t n, size_t cap, unsigned mask, int base);
/* The --stats line of frame i (view v, its quality or NULL, what ran,
 * total seconds), the same for render --local and --ring. */
void scene_print_stats(FILE *f, unsigned long i, const align_view_angles *v,
                       const char *quality, const align_frame_stats *st, double total_s);

/* The cut's world parts into s->opts in v's voxel coordinates (v NULL: the
 * volume is not known, and a world crop or a clip plane is an error).  0,
 * or -1 after printing an error. */
int scene_cut(scene *s, const align_volume *v);
/* The world-coordinate cut option given ("--clip", "--crop-world"), which
 * needs the volume, or NULL. */
const char *scene_cut_world(const scene *s);
/* Load the scene's volume (printing errors); NULL on failure. */
align_volume *scene_load_volume(const scene *s);
/* The transfer function, or a ramp over v's value range. */
align_tf *scene_load_tf(const scene *s, const align_volume *v);
/* What error e of a frame of v from view va means, naming the setting
 * behind it where the library says only "out of range" (scene_why.c):
 * align_strerror(e), or the text written to buf. */
const char *scene_frame_why(const scene *s, const align_volume *v, const align_view_angles *va,
                            int e, char *buf, size_t len);
/* align_frame_default_size() of v, 0; or -1 after an error that says why
 * and that --size (and --zoom) help. */
int scene_default_size(const align_volume *v, size_t *w, size_t *h);

#endif
