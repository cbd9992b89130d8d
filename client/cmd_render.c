/* alignctl render: frames from a stream of viewing angles. */
#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"
#include "frameout.h"
#include "ringcmd.h"
#include "stop.h"
#include "views.h"
#include "volfmt.h"

static void render_usage(FILE *f)
{
	fprintf(f,
	  "usage: alignctl render --local [--scene FILE] [--volume FILE] [--angles FILE|-]\n"
	  "                       [--out PATTERN|-] [options]\n"
	  "       alignctl render --ring FILE [--volume FILE] [--latest] [--interactive] [--node I]\n"
	  "                       [--timeout S] [--angles FILE|-] [--out PATTERN|-] [options]\n"
	  "       mpirun -np P alignctl render --mpi [--scene FILE] [--volume FILE] ... [options]\n"
	  "\n"
	  "Renders one frame per line of the angle stream ('yaw [pitch [roll]]' in degrees,\n"
	  "'#' comments), aligning the volume incrementally from each frame to the next.\n"
	  "  --local              run the whole pipeline in this process\n"
	  "  --ring FILE          on the alignd ring the file lists (one host:port a line);\n"
	  "                       --volume is submitted first with the pads the options need,\n"
	  "                       without it the ring's volume is rendered (then --tf is needed)\n"
	  "  --mpi                on the ranks of an MPI job (mpirun, srun), one node each;\n"
	  "                       rank 0 reads the volume and angles and writes the frames\n"
	  "  --latest             (ring) drop views queued behind a frame for the newest\n"
	  "  --interactive        (local, ring) as --latest, and while views queue up or come\n"
	  "                       less than a pause apart, a cheap preview of the newest\n"
	  "                       (one sample a slice, no lights, every other ray column); the\n"
	  "                       full frame follows once the stream pauses or ends (EXR:\n"
	  "                       alignQuality)\n"
	  "  --pause S            seconds without a new view that make a pause (default 0.1)\n"
	  "  --node I, --timeout S  (ring) entry node (default: the first that answers) and\n"
	  "                       seconds to wait for a frame (default 30)\n"
	  "  --key FILE           (ring) the cluster key, instead of the ring file's 'key' line\n");
	fprintf(f,
	  "  --scene FILE         settings from a scene file (conf/example.scene); options override\n"
	  "  --volume FILE        NRRD (.nrrd/.nhdr), NIfTI (.nii/.nii.gz), raw (.raw with\n"
	  "                       --raw), or phantom:KIND:N\n"
	  "  --ignore-orientation take the file's directions as spacings only, voxels as\n"
	  "                       stored (oblique ones need it)\n"
	  "  --raw NX,NY,NZ,TYPE[,big]   dimensions and type of a raw volume\n"
	  "  --spacing SX,SY,SZ   voxel spacing, overriding the file's\n"
	  "  --max-volume BYTES   most memory the volume may take (K, M, G; default 1G)\n"
	  "  --angles FILE|-      the angle stream (default -: standard input, read as it arrives)\n"
	  "  --tf FILE            transfer function: 'value r g b a' lines, or a ParaView preset\n"
	  "                       (JSON with RGBPoints and Points; see alignctl(1)); default:\n"
	  "                       a grey ramp over the volume's values\n"
	  "  --sampling nearest|bilinear|trilinear   (default nearest)\n"
	  "  --samples K          samples per slice interval (default 1)\n"
	  "  --classify pre|post  classify voxels or samples (default post)\n"
	  "  --mode composite|mip (default composite)\n"
	  "  --light X,Y,Z        a directional light (repeat for more); turns shading on\n"
	  "  --shading KA,KD,KS,N Blinn-Phong coefficients, KA, KD, KS in [0, 1], N in\n"
	  "                       [0, 1e4] (default 0.3,0.7,0.3,20)\n"
	  "  --ert A              early ray termination opacity, 0 turns it off (default 0.99)\n"
	  "  --opacity-unit L     world length whose opacity the transfer function gives\n"
	  "                       (VTK's scalar opacity unit distance; default 1)\n"
	  "  --skip on|off        empty-space skipping (default on)\n");
	fprintf(f,
	  "  --crop X0,X1,Y0,Y1,Z0,Z1   keep only this box, in voxel indices (inclusive;\n"
	  "                       the ring needs no volume for it); --crop-world: in world\n"
	  "                       coordinates (origin + index * spacing)\n"
	  "  --clip NX,NY,NZ,D    keep the half-space NX x + NY y + NZ z <= D, world\n"
	  "                       coordinates; repeat for up to 6 planes\n"
	  "  --clip-view D        keep what lies at depth D or beyond: a plane facing the\n"
	  "                       camera, D world units from the centre along the view\n"
	  "                       (0: through the centre); turns with the view\n"
	  "  --size WxH           frame size (default: the volume's diagonal, square)\n"
	  "  --zoom Z             pixels per world unit (default 1)\n"
	  "  --background R,G,B   linear colour behind the volume in the 8-bit outputs: PPM\n"
	  "                       composites over it, PNG records it (bKGD) and keeps alpha;\n"
	  "                       EXR ignores it (default black)\n"
	  "  --nodes P            simulated processing units (default 1)\n"
	  "  --partition slab|cyclic   (default slab)\n"
	  "  --half               half-float EXR (default float; PNG and PPM ignore it)\n"
	  "  --exr-compression C  none, rle (default: cheap, shrinks the empty space), zips or\n"
	  "                       zip (smallest, slower to write), piz (for noisy images)\n"
	  "  --stats              per frame on stderr: align, render, warp times; samples\n"
	  "                       taken and skipped; bytes shifted (ring: the frame's bytes\n"
	  "                       to the client, and per node the alignment bytes it sent\n"
	  "                       right and left, tile bytes on its links right and left)\n"
	  "  --out PATTERN|-      one file per frame, the pattern holding one %%d, its format by\n"
	  "                       extension: .exr (OpenEXR, linear, premultiplied alpha),\n"
	  "                       .png (8-bit sRGB, straight alpha), .ppm (8-bit sRGB over the\n"
	  "                       background); missing directories are made.  - : the .ppm\n"
	  "                       bytes as a stream on stdout (e.g. into ffplay)\n");
}

/* One frame of view va (number i, at level: --interactive's, else -1)
 * rendered and handed to fo; stats or progress said.  0, 1 for a frame
 * that failed (said), -1 when the output failed (said by cli_report). */
static int frame_out(const scene *s, const align_volume *v, align_renderer *r, int *set,
                     int level, const align_view_angles *va, unsigned long i,
                     const char *where, align_frame *f, frameout *fo, int tty)
{
	align_frame_stats st;
	double t0 = views_now();
	int e = 0;
	if (level >= 0 && level != *set) {
		align_render_opts lo;
		level_opts(level, &s->opts, &lo);
		if ((e = align_renderer_set(r, NULL, &lo)) == 0)
			*set = level;
	}
	if (e || (e = align_renderer_frame(r, va, s->zoom, f, &st)) != 0) {
		char why[256];
		cli_error("%s: frame %lu: %s", where, i, scene_frame_why(s, v, va, e, why, sizeof why));
		return 1;
	}
	align_error err = {0, ""};
	const char *q = level >= 0 ? level_names[level] : NULL;
	if (frameout_write_q(fo, f, i, q, &err) != 0)
		return -1;
	if (s->stats)
		scene_print_stats(stderr, i, va, q, &st, views_now() - t0);
	else if (tty)
		fprintf(stderr, "\rframe %lu", i);
	return 0;
}

/* render --local --interactive: views as they arrive, paced (views.h). */
static int run_paced(const scene *s, const align_volume *vol, align_renderer *r,
                     align_frame *f, frameout *fo, int fd, int tty, unsigned long *frames)
{
	views *l = calloc(1, sizeof *l);
	if (!l)
		return cli_error("out of memory");
	l->fd = fd;
	l->name = s->angles;
	pacer pc = {1, 1, s->pause, 0, {{0, 0, 0}, 0, 0}, 0};
	int rc = CLI_OK, set = LEVEL_FULL, level;
	for (;;) {
		view v;
		double wait;
		if (stop_signal() || views_drain(l)) {
			rc = stop_signal() ? CLI_OK : CLI_FAIL;
			break;
		}
		int next = pacer_next(&pc, l, views_now(), &v, &level, &wait);
		if (next < 0)
			break;
		if (next == 0) { /* wait for input or the end of a pause */
			struct pollfd pf = {l->fd, POLLIN, 0};
			int w = poll(&pf, 1, wait < 0 ? -1 : (int)(wait * 1e3) + 1);
			if (w > 0 && views_read(l)) {
				rc = CLI_FAIL;
				break;
			}
			continue;
		}
		char where[1100];
		snprintf(where, sizeof where, "%s:%lu", s->angles, v.line);
		int k = frame_out(s, vol, r, &set, level, &v.a, v.index, where, f, fo, tty);
		if (k < 0) {
			rc = CLI_FAIL;
			break;
		}
		if (k > 0)
			l->bad = 1;
		else
			(*frames)++;
	}
	if (rc == CLI_OK && l->bad)
		rc = CLI_FAIL;
	free(l->q);
	free(l);
	return rc;
}

static int run(scene *s)
{
	int rc = CLI_FAIL;
	align_volume *v = scene_load_volume(s);
	align_tf *tf = v ? scene_load_tf(s, v) : NULL;
	align_renderer *r = NULL;
	align_frame *f = NULL;
	frameout fo = {.q = NULL};
	FILE *in = NULL;
	char line[ALIGN_ANGLE_LINE_MAX + 2];
	if (!tf || scene_cut(s, v) ||
	    volsrc_check_torus(s->volume, v->nx, v->ny, v->nz, align_type_size(v->type), s->nodes,
	                       s->partition))
		goto out;
	int e = align_renderer_create(&r, v, s->nodes, s->partition, tf, &s->opts);
	if (e) {
		if (e == ALIGN_ENODES)
			cli_nodes_error("render", s->nodes, v->nx, s->volume);
		else
			cli_error("cannot set up %u node(s) for %s: %s", s->nodes, s->volume,
			          align_strerror(e));
		goto out;
	}
	size_t w = s->w, h = s->h;
	if (!w && scene_default_size(v, &w, &h))
		goto out;
	/* The frame and the writer's two copies, float RGBA: past the
	 * machine's memory the kernel would kill us part way, not refuse. */
	double need = 3.0 * 16 * (double)w * (double)h;
	double have = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE);
	if (have > 0 && need > have) {
		cli_error("a %zux%zu frame takes %.3g GB (the frame and the writer's two copies, "
		          "float RGBA), more than this machine's %.3g GB: give a smaller --size",
		          w, h, need / 1e9, have / 1e9);
		goto out;
	}
	if ((e = align_frame_create(&f, w, h)) != 0) {
		cli_align_error(e, "frame");
		goto out;
	}
	align_error oerr = {0, ""};
	if (frameout_open(&fo, s->out, s->half, s->exr_compression, s->background, &oerr) ||
	    frameout_start(&fo, cli_report, &oerr)) {
		cli_error("%s", oerr.msg);
		goto out;
	}
	stop_graceful(1);
	in = strcmp(s->angles, "-") == 0 ? stdin : fopen(s->angles, "r");
	if (!in) {
		cli_error("%s: %s", s->angles, strerror(errno));
		goto out;
	}
	int tty = isatty(2) && !s->stats, bad = 0;
	unsigned long frame = 0, lineno = 0;
	size_t got;
	int more;
	rc = CLI_OK;
	if (s->interactive) {
		rc = run_paced(s, v, r, f, &fo, fileno(in), tty, &frame);
		if (tty && frame)
			fputc('\n', stderr);
		goto out;
	}
	for (;;) {
		/* A signal ends the loop, here or by interrupting the read (stop.h). */
		more = stop_signal() ? 0 : cli_read_line(in, line, sizeof line, &got);
		if (!more)
			break;
		lineno++;
		align_view_angles va;
		align_error err = {0, ""};
		int k = more < 0 ? ALIGN_ELIMIT : align_angles_parse_buf(line, got, &va, &err);
		if (k == ALIGN_ELIMIT)
			snprintf(err.msg, sizeof err.msg, "line longer than %d bytes", ALIGN_ANGLE_LINE_MAX);
		if (k < 0) {
			cli_error("%s:%lu: %s", s->angles, lineno, err.msg);
			bad = 1;
			continue;
		}
		if (k == 0)
			continue;
		char where[1100];
		snprintf(where, sizeof where, "%s:%lu", s->angles, lineno);
		int set = LEVEL_FULL;
		k = frame_out(s, v, r, &set, -1, &va, frame, where, f, &fo, tty);
		if (k < 0) {
			rc = CLI_FAIL;
			break;
		}
		if (k > 0) {
			bad = 1;
			continue;
		}
		frame++;
	}
	if (tty && frame)
		fputc('\n', stderr);
	if (ferror(in) && !stop_signal()) {
		cli_error("%s: read error", s->angles);
		rc = CLI_FAIL;
	}
	if (bad && rc == CLI_OK)
		rc = CLI_FAIL;
out:;
	/* The frames still being written: a late failure fails the run. */
	align_error cerr = {0, ""};
	if (frameout_close(&fo, &cerr) != 0 && rc != CLI_USAGE)
		rc = CLI_FAIL; /* said by cli_report */
	if (in && in != stdin)
		fclose(in);
	align_frame_destroy(f);
	align_renderer_destroy(r);
	align_tf_destroy(tf);
	align_volume_destroy(v);
	return rc;
}

int cmd_render(int argc, char **argv)
{
	scene s;
	scene_defaults(&s);
	int local = 0, mpi = 0, pause_set = 0, nodes_set = 0;
	const char *ring_only = NULL; /* the first option given that only a ring takes */
	ring_render rr = {NULL, NULL, -1, 30, 0, 0, NULL};
	/* render's own options, then every scene key as --KEY. */
	static const struct option own[] = {
		{"help", no_argument, NULL, 'h'}, {"local", no_argument, NULL, 'l'},
		{"mpi", no_argument, NULL, 'M'}, {"latest", no_argument, NULL, 'L'},
		{"key", required_argument, NULL, 'k'}, {"ring", required_argument, NULL, 'r'},
		{"node", required_argument, NULL, 'n'}, {"timeout", required_argument, NULL, 't'},
		{"stats", no_argument, NULL, 'S'}, {"ignore-orientation", no_argument, NULL, 'I'},
		{"scene", required_argument, NULL, 's'}, {"interactive", no_argument, NULL, 'i'},
		{"pause", required_argument, NULL, 'p'}, {NULL, 0, NULL, 0},
	};
	enum { KEY = 256 }; /* scene key i is option KEY + i */
	struct option lo[64];
	scene_options(lo, cli_opt_add(lo, 0, 64, own), 64, 0, KEY);
	/* The scene first, so that options override it wherever they stand. */
	cli_getopt g = CLI_GETOPT(argc, argv, lo, "render", "render", render_usage);
	for (int c; (c = cli_opt_next(&g)) != CLI_OPT_END;) {
		if (c < 0)
			return cli_opt_exit(c);
		if (c == 's' && scene_read(&s, g.arg))
			return CLI_FAIL;
	}
	g.started = 0;
	for (int c; (c = cli_opt_next(&g)) != CLI_OPT_END;) {
		const char *v = g.arg;
		size_t n;
		if ((c == 'k' || c == 'n' || c == 't') && !ring_only)
			ring_only = lo[g.index].name;
		switch (c) {
		case 'l': local = 1; break;
		case 'M': mpi = 1; break;
		case 'L': rr.latest = 1; break;
		case 'k': rr.key = v; break;
		case 'r': rr.ring = v; break;
		case 'n':
			if (cli_parse_size(v, &n) || n >= RING_MAX_NODES)
				return cli_usage("render", "render: --node '%s': want a node index, 0..%d", v,
				                 RING_MAX_NODES - 1);
			rr.node = (int)n;
			break;
		case 't':
			if (cli_parse_size(v, &n) || !n || n > 86400)
				return cli_usage("render", "render: --timeout '%s': want a whole number of "
				                 "seconds, 1..86400", v);
			rr.timeout = n;
			break;
		case 'S': s.stats = 1; break;
		case 'i': s.interactive = 1; break;
		case 'p':
			if (cli_parse_double(v, &s.pause) || s.pause < 0 || s.pause > 3600)
				return cli_usage("render", "render: --pause '%s': want seconds, 0..3600", v);
			pause_set = 1;
			break;
		case 'I': s.read_flags |= ALIGN_IGNORE_ORIENTATION; break;
		case 's': break; /* read above */
		default: {
			const scene_key *k = &scene_keys[c - KEY];
			/* lights and clip planes on the command line replace the scene's */
			if (strcmp(k->name, "light") == 0 && !s.lights_set) {
				s.opts.nlights = 0;
				s.lights_set = 1;
			}
			if (strcmp(k->name, "clip") == 0 && !s.clips_set) {
				s.nclips = 0;
				s.clips_set = 1;
			}
			nodes_set |= strcmp(k->name, "nodes") == 0;
			char msg[256];
			if (scene_set(&s, k->name, k->flags & SCENE_SWITCH ? "on" : v, NULL, msg, sizeof msg))
				return cli_usage("render", "%s", msg);
		}
		}
	}
	if (local + !!rr.ring + mpi != 1)
		return cli_usage("render", "render: say one of --local, --ring FILE, --mpi");
	if (!s.out[0])
		return cli_usage("render", "render: --out PATTERN or --out - is required");
	if (rr.latest && !rr.ring)
		return cli_usage("render", "render: --latest is for --ring");
	if (ring_only && !rr.ring)
		return cli_usage("render", "render: --%s is for --ring", ring_only);
	if (nodes_set && rr.ring)
		return cli_usage("render", "render: --nodes is for --local and --mpi: a ring has as "
		                 "many nodes as its file lists");
	if (pause_set && !s.interactive)
		return cli_usage("render", "render: --pause is for --interactive");
	if (s.interactive && mpi)
		return cli_usage("render", "render: --interactive is for --local and --ring, not --mpi "
		                 "(its ranks take every view in step)");
	/* ^C, TERM or HUP: stop taking frames, finish writing those rendered
	 * (no temporary file left), then end as the signal ends a program. */
	stop_init();
	int rc = rr.ring ? render_ring(&s, &rr) : mpi ? render_mpi(&s) : run(&s);
	stop_exit();
	return rc;
}

static void phantom_usage(FILE *f)
{
	fprintf(f, "usage: alignctl phantom --kind KIND --size N [--out FILE] [--gzip]\n"
	           "kinds:");
	for (const char *const *k = align_phantom_kinds(); *k; k++)
		fprintf(f, " %s", *k);
	fprintf(f, "\nWrites an N^3 test volume (default KIND.nrrd) as its name says: NRRD\n"
	           "(.nrrd; .nhdr with a detached .raw or, with --gzip, .raw.gz) or NIfTI-1\n"
	           "(.nii, .nii.gz).\n");
}

int cmd_phantom(int argc, char **argv)
{
	const char *kind = NULL, *out = NULL;
	size_t n = 0;
	int gzip = 0;
	static const struct option lo[] = {
		{"help", no_argument, NULL, 'h'}, {"gzip", no_argument, NULL, 'z'},
		{"kind", required_argument, NULL, 'k'}, {"out", required_argument, NULL, 'o'},
		{"size", required_argument, NULL, 's'}, {NULL, 0, NULL, 0},
	};
	cli_getopt g = CLI_GETOPT(argc, argv, lo, "phantom", "phantom", phantom_usage);
	for (int c; (c = cli_opt_next(&g)) != CLI_OPT_END;) {
		switch (c) {
		case CLI_OPT_BAD: case CLI_OPT_HELP: return cli_opt_exit(c);
		case 'z': gzip = 1; break;
		case 'k': kind = g.arg; break;
		case 'o': out = g.arg; break;
		default:
			if (cli_parse_size(g.arg, &n) || n == 0)
				return cli_usage("phantom", "--size '%s': want a whole number above 0", g.arg);
		}
	}
	if (!kind || !n)
		return cli_usage("phantom", "phantom: --kind and --size are required");
	char def[128];
	if (!out) {
		snprintf(def, sizeof def, "%s.nrrd", kind);
		out = def;
	}
	size_t ol = strlen(out);
	int nhdr = ol > 5 && strcmp(out + ol - 5, ".nhdr") == 0, nii = volfmt_is_nifti(out);
	if (!nhdr && !nii && !(ol > 5 && strcmp(out + ol - 5, ".nrrd") == 0))
		return cli_usage("phantom", "phantom: --out '%s': want a .nrrd, .nhdr, .nii or "
		                 ".nii.gz name", out);
	if (nii && gzip)
		return cli_usage("phantom", "phantom: --gzip is for NRRD; name a .nii.gz instead");
	align_volume *v;
	align_error err = {0, ""};
	int e = align_phantom(&v, kind, n, &err);
	if (e == ALIGN_EINVAL) /* --kind names no phantom: a bad value */
		return cli_usage("phantom", "phantom: --kind: %s", err.msg);
	if (e)
		return cli_error("phantom: %s", err.msg[0] ? err.msg : align_strerror(e));
	e = nii ? volfmt_write_nifti(v, out, &err)
	        : align_nrrd_write(v, out, gzip ? ALIGN_NRRD_GZIP : ALIGN_NRRD_RAW, nhdr, &err);
	align_volume_destroy(v);
	if (e)
		return cli_error("%s: %s", out, err.msg[0] ? err.msg : align_strerror(e));
	return CLI_OK;
}
