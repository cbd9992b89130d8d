/*
 * alignctl bench speed, part 3: render time per frame against VolPack
 * (Lacroute's shear-warp) on the same volume, image size and transfer
 * function.  The volume is VolPack's classic MRI-sized 128x128x84, a
 * Marschner-Lobb signal resampled to those dimensions, u8.
 *
 * VolPack runs its classified path as its examples do: vpClassifyScalars
 * once (normals and gradients from the scalars), then per frame a view
 * matrix, vpShadeTable (the lookup shader's table depends on the view)
 * and vpRenderClassifiedVolume.  It pre-classifies and pre-shades voxels,
 * resamples bilinearly within slices, and drops voxels under its minimum
 * opacity: our bilinear + shading is its quality where that drops nothing
 * one sees.  Its examples' 0.05 does not: the semi-transparent scene's
 * image then differs by up to 57/255 from VolPack's own without a
 * minimum, the iso-like one's by 20/255.  VP_MIN_OPACITY, 0.002, keeps
 * both within 1/255 of it, which each run checks (bench_scene).
 *
 * Opacity: both transfer functions give the opacity of one unit of
 * material (ours a world unit, VolPack's a voxel: the same at unit
 * spacing), each corrected for the length of its own steps.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "bench_speed.h"
#ifdef HAVE_VOLPACK
#include <volpack.h>
#endif

#define VX 128
#define VY 128
#define VZ 84
#define IMG 256
/* Both images span 1.5 of VolPack's units (its largest axis, 128 voxels)
 * across 256 pixels, so the rotated volume fits. */
#define HALF_WINDOW 0.75
#define ZOOM ((double)IMG / (2 * HALF_WINDOW * VX))
/* VolPack's minimum voxel opacity (see above). */
#define VP_MIN_OPACITY 0.002

/* Two scenes.  Iso-like: a band around the 0.5 iso-value, opaque from
 * 140, so most rays end early; constant colour so that VolPack's one
 * material carries it exactly.  Semi-transparent, the usual case for MRI
 * and CT: opacity rising slowly from 30, most rays cross the whole volume.
 * Its colours vary with the value, which VolPack's one material cannot
 * carry: VolPack shades it white (more materials would only cost it more),
 * with the same opacities -- the work is the same, the colours are not. */
typedef struct scene {
	const char *name, *tf;
	float rgb[3]; /* VolPack's material */
	unsigned views, passes; /* views a pass (see view_of), measured passes */
	int turn;               /* views in 1-degree steps (else the four of iso_views) */
} scene;
/* The iso-like scene takes four views 20-25 degrees apart, each pass the
 * same: every frame a large alignment.  The semi-transparent one is the
 * issue's: 90 frames in 1-degree steps, a turn in nine passes of ten. */
static const scene scenes[] = {
	{"iso-like", "0 1 0.8 0.5 0\n115 1 0.8 0.5 0\n140 1 0.8 0.5 0.78\n255 1 0.8 0.5 0.78\n",
	 {1, 0.8f, 0.5f}, 4, 10, 0},
	{"semi-transparent", "0 0 0 0 0\n30 0.2 0.3 0.9 0\n60 0.9 0.6 0.3 0.08\n120 1 1 1 0.25\n"
	                     "255 1 1 1 0.6\n",
	 {1, 1, 1}, 10, 9, 1},
};
static const double light[3] = {0.3, 0.3, 1};
static const align_view_angles iso_views[] = {{10, 15, 0}, {35, 15, 0}, {60, 15, 0}, {80, 15, 0}};

/* View w of pass p (p >= 1 measured; 0 warms up with pass 1's views), w
 * in 0 .. sc->views, 0 the untimed frame before the pass's first view:
 * the one before it in the turn, or the last of the four. */
static align_view_angles view_of(const scene *sc, unsigned p, size_t w)
{
	if (!sc->turn)
		return iso_views[w ? w - 1 : sc->views - 1];
	size_t i = (p ? p - 1 : 0) * sc->views + w; /* 1 for the turn's first view */
	align_view_angles v = {9 + (double)i, 15, 0};
	return v;
}

static align_volume *phantom(void)
{
	align_volume *v;
	if (align_volume_create(&v, VX, VY, VZ, ALIGN_U8))
		return NULL;
	for (size_t z = 0; z < VZ; z++)
		for (size_t y = 0; y < VY; y++)
			for (size_t x = 0; x < VX; x++)
				align_volume_set(v, x, y, z,
				                 255 * align_marschner_lobb(-1 + 2.0 * x / (VX - 1),
				                                            -1 + 2.0 * y / (VY - 1),
				                                            -1 + 2.0 * z / (VZ - 1)));
	return v;
}

/* Optional: BENCH_IMAGES=DIR writes both renders of the first view, to
 * check by eye that the two set-ups show the same thing. */
static void save_ppm(const char *name, const unsigned char *rgb)
{
	const char *dir = getenv("BENCH_IMAGES");
	char path[1100];
	if (!dir)
		return;
	snprintf(path, sizeof path, "%s/%s", dir, name);
	FILE *f = fopen(path, "wb");
	if (!f)
		return;
	fprintf(f, "P6\n%d %d\n255\n", IMG, IMG);
	fwrite(rgb, 3, (size_t)IMG * IMG, f);
	fclose(f);
}

#ifdef HAVE_VOLPACK
typedef struct vp_voxel {
	unsigned short normal;
	unsigned char scalar, grad;
} vp_voxel;
enum { NORM_FIELD, SCALAR_FIELD, GRAD_FIELD };

static int vp_fail(vpContext *vpc, const char *what)
{
	cli_error("VolPack %s: %s", what, vpGetErrorString(vpGetError(vpc)));
	return -1;
}

/* VolPack's classified path, set up once: its context and image. */
typedef struct vp_run {
	vpContext *vpc;
	unsigned char *img;
} vp_run;

static void vp_close(vp_run *vr)
{
	if (vr->vpc)
		vpDestroyContext(vr->vpc);
	free(vr->img);
	vr->vpc = NULL, vr->img = NULL;
}

static int vp_open(vp_run *vr, const align_volume *v, const align_tf *tf, const float tf_rgb[3],
                   double min_opacity)
{
	static float shade[(VP_NORM_MAX + 1) * 3];
	static float opac[VP_SCALAR_MAX + 1];
	unsigned char *img = vr->img = malloc((size_t)IMG * IMG * 3);
	vpContext *vpc = vr->vpc = vpCreateContext();
	vp_voxel *dummy = NULL;
	if (!img || !vpc)
		goto out;
	for (int i = 0; i <= VP_SCALAR_MAX; i++) {
		float c[4];
		align_tf_eval(tf, i, c);
		opac[i] = c[3];
	}
	if (vpSetVolumeSize(vpc, VX, VY, VZ) ||
	    vpSetVoxelSize(vpc, sizeof(vp_voxel), 3, 1, 1) ||
	    vpSetVoxelField(vpc, NORM_FIELD, sizeof dummy->normal, vpFieldOffset(dummy, normal),
	                    VP_NORM_MAX) ||
	    vpSetVoxelField(vpc, SCALAR_FIELD, sizeof dummy->scalar, vpFieldOffset(dummy, scalar),
	                    VP_SCALAR_MAX) ||
	    vpSetVoxelField(vpc, GRAD_FIELD, sizeof dummy->grad, vpFieldOffset(dummy, grad),
	                    VP_GRAD_MAX)) {
		vp_fail(vpc, "volume");
		goto out;
	}
	if (vpSetClassifierTable(vpc, 0, SCALAR_FIELD, opac, sizeof opac) ||
	    vpSetd(vpc, VP_MIN_VOXEL_OPACITY, min_opacity) ||
	    vpClassifyScalars(vpc, v->data, (int)align_volume_bytes(v), SCALAR_FIELD, GRAD_FIELD,
	                      NORM_FIELD)) {
		vp_fail(vpc, "classification");
		goto out;
	}
	/* Blinn-Phong as ours: ka*c + kd*c*|N.L| + ks*|N.H|^20, two-sided. */
	double ka = 0.3, kd = 0.7, ks = 0.3;
	if (vpSetLookupShader(vpc, 3, 1, NORM_FIELD, shade, sizeof shade, 0, NULL, 0) ||
	    vpSetMaterial(vpc, VP_MATERIAL0, VP_AMBIENT, VP_BOTH_SIDES, ka * tf_rgb[0],
	                  ka * tf_rgb[1], ka * tf_rgb[2]) ||
	    vpSetMaterial(vpc, VP_MATERIAL0, VP_DIFFUSE, VP_BOTH_SIDES, kd * tf_rgb[0],
	                  kd * tf_rgb[1], kd * tf_rgb[2]) ||
	    vpSetMaterial(vpc, VP_MATERIAL0, VP_SPECULAR, VP_BOTH_SIDES, ks, ks, ks) ||
	    vpSetMaterial(vpc, VP_MATERIAL0, VP_SHINYNESS, VP_BOTH_SIDES, 20, 0, 0) ||
	    vpSetLight(vpc, VP_LIGHT0, VP_DIRECTION, light[0], light[1], light[2]) ||
	    vpSetLight(vpc, VP_LIGHT0, VP_COLOR, 1, 1, 1) || vpEnable(vpc, VP_LIGHT0, 1) ||
	    vpEnable(vpc, VP_LIGHT_BOTH_SIDES, 1) ||
	    vpSetImage(vpc, img, IMG, IMG, IMG * 3, VP_RGB) ||
	    vpSetd(vpc, VP_MAX_RAY_OPACITY, 0.99) || vpCurrentMatrix(vpc, VP_PROJECT) ||
	    vpIdentityMatrix(vpc) ||
	    vpWindow(vpc, VP_PARALLEL, -HALF_WINDOW, HALF_WINDOW, -HALF_WINDOW, HALF_WINDOW, -1, 1)) {
		vp_fail(vpc, "set-up");
		goto out;
	}
	return 0;
out:
	vp_close(vr);
	return -1;
}

/* One VolPack frame of view w.  VolPack's viewer looks along +z of the
 * rotated volume, ours along -z (the design conventions, DESIGN.md: the
 * camera sits on +z at yaw 0): a half turn about y and the pitch reversed
 * give VolPack the side we see, the same rays through the same voxels
 * (its picture comes out mirrored left to right against ours, which costs
 * nothing; BENCH_IMAGES=DIR shows both). */
static int vp_frame(vp_run *vr, align_view_angles w, int save)
{
	vpContext *vpc = vr->vpc;
	if (vpCurrentMatrix(vpc, VP_MODEL) || vpIdentityMatrix(vpc) ||
	    vpRotate(vpc, VP_X_AXIS, -w.pitch) || vpRotate(vpc, VP_Y_AXIS, w.yaw + 180) ||
	    vpShadeTable(vpc) || vpRenderClassifiedVolume(vpc))
		return vp_fail(vpc, "render");
	if (save)
		save_ppm("volpack.ppm", vr->img);
	return 0;
}

/* What VolPack's minimum opacity drops that one sees: the most an 8-bit
 * channel of its image of the scene's first view changes against VolPack
 * without a minimum; -1 if either fails. */
static int vp_dropped(vp_run *vr, const align_volume *v, const align_tf *tf, const scene *sc)
{
	vp_run all = {NULL, NULL};
	align_view_angles va = view_of(sc, 1, 1);
	int worst = -1;
	if (vp_open(&all, v, tf, sc->rgb, 0) == 0 && vp_frame(vr, va, 0) == 0 &&
	    vp_frame(&all, va, 0) == 0) {
		worst = 0;
		for (size_t k = 0; k < (size_t)IMG * IMG * 3; k++) {
			int d = abs(vr->img[k] - all.img[k]);
			worst = d > worst ? d : worst;
		}
	}
	vp_close(&all);
	return worst;
}
#endif

/* One of our rows, set up once: its renderer and frame, and what its
 * measured frames took. */
typedef struct ours_run {
	align_renderer *r;
	align_frame *f;
	double t, cpu, split[3]; /* wall time, this thread's CPU time */
	unsigned frames;
	align_render_stats rs;
} ours_run;

static void ours_close(ours_run *o)
{
	align_frame_destroy(o->f);
	align_renderer_destroy(o->r);
	o->f = NULL, o->r = NULL;
}

static int ours_open(ours_run *o, const align_volume *v, const align_tf *tf, int sampling,
                     int classify, unsigned lights, unsigned threads)
{
	align_render_opts ro;
	align_render_opts_default(&ro);
	ro.sampling = sampling;
	ro.classify = classify;
	ro.nlights = lights;
	memcpy(ro.light[0], light, sizeof light);
	memset(o, 0, sizeof *o);
	if (align_renderer_create(&o->r, v, 1, ALIGN_PART_SLAB, tf, &ro))
		return -1;
	align_renderer_threads(o->r, threads);
	if (align_frame_create(&o->f, IMG, IMG)) {
		ours_close(o);
		return -1;
	}
	return 0;
}

/* One frame of view w (1 node); counted when measured. */
static int ours_frame(ours_run *o, align_view_angles w, int measured, int save)
{
	align_frame_stats st;
	double t0 = proc_now(), c0 = proc_thread_cpu();
	if (align_renderer_frame(o->r, &w, ZOOM, o->f, &st))
		return -1;
	if (measured) {
		o->t += proc_now() - t0;
		o->cpu += proc_thread_cpu() - c0;
		o->frames++;
		o->split[0] += st.align_s, o->split[1] += st.render_s, o->split[2] += st.warp_s;
		o->rs.rays += st.render.rays, o->rs.samples += st.render.samples;
		o->rs.skipped += st.render.skipped, o->rs.terminated += st.render.terminated;
	}
	if (save && getenv("BENCH_IMAGES")) {
		unsigned char *rgb = malloc((size_t)IMG * IMG * 3);
		for (size_t k = 0; rgb && k < (size_t)IMG * IMG * 3; k++) {
			float c = o->f->rgba[k / 3 * 4 + k % 3] * 255;
			rgb[k] = (unsigned char)(c > 255 ? 255 : c < 0 ? 0 : c);
		}
		if (rgb)
			save_ppm("ours.ppm", rgb);
		free(rgb);
	}
	return 0;
}

static const struct {
	const char *what;
	int scene; /* -1: every scene */
	int sampling, classify;
	unsigned lights, threads;
	double goal; /* NAN: a row with no goal */
} runs[] = {
	{"bilinear+shading, all threads", 0, ALIGN_SAMPLE_BILINEAR, ALIGN_CLASSIFY_POST, 1, 0, 1},
	{"bilinear+shading, 1 thread", -1, ALIGN_SAMPLE_BILINEAR, ALIGN_CLASSIFY_POST, 1, 1, 1},
	{"bilinear+shading, pre-class, all threads", 0, ALIGN_SAMPLE_BILINEAR, ALIGN_CLASSIFY_PRE, 1,
	 0, 1},
	{"trilinear+shading, all threads", 0, ALIGN_SAMPLE_TRILINEAR, ALIGN_CLASSIFY_POST, 1, 0, 1.5},
	/* What the 1-thread row would take if its gradients and shading were
	 * free: the floor under any way of shading (man/benchmarks.md). */
	{"bilinear, no light, 1 thread (floor)", -1, ALIGN_SAMPLE_BILINEAR, ALIGN_CLASSIFY_POST, 0, 1,
	 NAN},
};
#define NRUNS (sizeof runs / sizeof runs[0])

/* One scene: VolPack's time, then ours, each a row.  Passes interleave --
 * VolPack's views of the pass, then each of our rows' -- so that all see the
 * machine alike and the ratios hold when its speed drifts (by up to 2x
 * from one run to the next on this project's VM). */
static int bench_scene(bench *b, const align_volume *v, const scene *sc, int save)
{
	align_tf *tf;
	align_error err;
	if (align_tf_parse(sc->tf, strlen(sc->tf), &tf, &err))
		return cli_error("bench tf: %s", err.msg);
	unsigned passes = b->quick ? 1 : sc->passes;
	int first = sc == &scenes[0], rc = CLI_OK;
	ours_run ours[NRUNS];
	int use[NRUNS];
	for (size_t i = 0; i < NRUNS; i++)
		use[i] = runs[i].scene < 0 || &scenes[runs[i].scene] == sc;
	double vp = NAN, vpc = NAN; /* wall and CPU time */
	int dropped = -1;           /* vp_dropped() */
	const char *why = "VolPack not installed (apt-get install libvolpack1-dev)";
#ifdef HAVE_VOLPACK
	vp_run vr = {NULL, NULL};
	int vpok = vp_open(&vr, v, tf, sc->rgb, VP_MIN_OPACITY) == 0;
	double vt = 0, vc = 0;
	unsigned vframes = 0;
	why = first ? "classified, lookup shader, 1 light, ert 0.99, 1 thread"
	            : "as above, the same opacities, one white material";
#endif
	/* BENCH_SERIAL (tests/bench/callgrind.sh): one row after another, each
	 * renderer created just before its frames, and no untimed frames (w
	 * 0 below: instructions do not depend on caches). */
	int serial = getenv("BENCH_SERIAL") != NULL;
	size_t w0 = serial ? 1 : 0;
	for (size_t k = 0; k < (serial ? NRUNS : 1); k++) {
		int in[NRUNS];
		for (size_t i = 0; i < NRUNS; i++) {
			in[i] = use[i] && (!serial || i == k);
			if (in[i] && ours_open(&ours[i], v, tf, runs[i].sampling, runs[i].classify,
			                       runs[i].lights, runs[i].threads)) {
				rc = cli_error("bench: cannot set up our renderer");
				in[i] = use[i] = 0;
			}
		}
		/* Pass 0 warms up.  Each pass: VolPack's views, then each row's,
		 * each run after an untimed frame of the view before (view_of), so
		 * that every one meets its own data in the caches as a renderer
		 * does frame after frame, and the turn's first frame is a step. */
		for (unsigned p = 0; p <= passes && rc == CLI_OK; p++) {
			int shot = save && p == 0 && k == 0, saved = 0;
#ifdef HAVE_VOLPACK
			for (size_t w = w0; vpok && k == 0 && w <= sc->views; w++) {
				align_view_angles va = view_of(sc, p, w);
				double t0 = proc_now(), c0 = proc_thread_cpu();
				if (vp_frame(&vr, va, shot && w == 1) != 0)
					vpok = 0;
				else if (p > 0 && w > 0)
					vt += proc_now() - t0, vc += proc_thread_cpu() - c0, vframes++;
			}
#endif
			for (size_t i = 0; i < NRUNS && rc == CLI_OK; i++)
				for (size_t w = w0; in[i] && w <= sc->views && rc == CLI_OK; w++) {
					align_view_angles va = view_of(sc, p, w);
					if (ours_frame(&ours[i], va, p > 0 && w > 0,
					               shot && w == 1 && !saved++))
						rc = cli_error("bench: ours %s, %s failed", sc->name,
						               runs[i].what);
				}
		}
		for (size_t i = 0; i < NRUNS; i++)
			if (in[i])
				ours_close(&ours[i]);
	}
#ifdef HAVE_VOLPACK
	if (vpok && vframes)
		vp = vt / vframes * 1e3, vpc = vc / vframes * 1e3;
	if (vpok)
		dropped = vp_dropped(&vr, v, tf, sc);
	vp_close(&vr);
#endif
	if (isnan(vp) && first)
		printf("  %s\n", why);
	char name[72];
	snprintf(name, sizeof name, "VolPack, %s (reference)", sc->name);
	char note[256];
	if (isnan(vpc))
		snprintf(note, sizeof note, "%s", why);
	else
		snprintf(note, sizeof note,
		         "%s; min opacity %g, its image within %d/255 of none; wall time, CPU time "
		         "%.3f ms",
		         why, VP_MIN_OPACITY, dropped, vpc);
	bench_add(b, name, "ms", vp, NAN, NAN, GOAL_NONE, 0, note);
	/* Rows on one thread against VolPack (one thread too) in CPU time,
	 * which time slices lent to other processes do not inflate; rows on
	 * more threads in wall time, as they must be. */
	for (size_t i = 0; i < NRUNS; i++) {
		if (!use[i])
			continue;
		ours_run *o = &ours[i];
		int one = runs[i].threads == 1;
		double n = o->frames ? o->frames : 1;
		double ms = o->frames ? (one ? o->cpu : o->t) / n * 1e3 : NAN;
		snprintf(name, sizeof name, "ours %s, %s", sc->name, runs[i].what);
		snprintf(note, sizeof note,
		         "%s; per frame: align %.2f + render %.2f + warp %.2f ms; ert 0.99; "
		         "%llu rays, %llu samples, %llu skipped, %llu stopped early; %u frames%s%s",
		         one ? "CPU time" : "wall time",
		         o->split[0] / n * 1e3, o->split[1] / n * 1e3, o->split[2] / n * 1e3,
		         (unsigned long long)(o->rs.rays / n), (unsigned long long)(o->rs.samples / n),
		         (unsigned long long)(o->rs.skipped / n),
		         (unsigned long long)(o->rs.terminated / n), o->frames,
		         sc->turn ? " in 1-degree steps" : "", serial ? "" : "; passes interleaved");
		bench_add(b, name, "ms", ms, one ? vpc : vp, NAN,
		          isnan(runs[i].goal) ? GOAL_NONE : GOAL_LE, runs[i].goal, note);
	}
	align_tf_destroy(tf);
	return rc;
}

int bench_volpack(bench *b)
{
	printf("3. render time per frame against VolPack, %dx%dx%d u8 to %dx%d\n", VX, VY, VZ, IMG, IMG);
	align_volume *v = phantom();
	if (!v)
		return cli_error("bench volpack: out of memory");
	/* BENCH_IMAGES=DIR keeps the first view of the scene named by
	 * BENCH_SCENE (default the first). */
	const char *want = getenv("BENCH_SCENE");
	int rc = CLI_OK;
	for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; i++) {
		int save = want ? !strcmp(want, scenes[i].name) : i == 0;
		int r = bench_scene(b, v, &scenes[i], save);
		rc = rc == CLI_OK ? r : rc;
	}
	align_volume_destroy(v);
	return rc;
}
