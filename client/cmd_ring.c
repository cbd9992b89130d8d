/*
 * alignctl submit, status, align: the ring commands.  `align --local` runs
 * the same angles through align_dvol in this process and prints the same
 * lines, so a ring's answers can be diffed against the library's.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>
#include "cli.h"
#include "ringcmd.h"
#include "scene.h"

typedef struct ropts {
	const char *ring, *key;
	int node;
	size_t timeout;
	const char *volume, *raw, *phantom;
	size_t size;
	int partition;
	size_t pad, nodes;
	int pad_set;
	double spacing[3];      /* 0: the volume's own */
	const char *angles;
	int checksums, local;
	unsigned read_flags;    /* --ignore-orientation */
	size_t window;          /* --window: bytes of the file held at once */
	scene sc;               /* render options, for the pad they need */
} ropts;

static void usage(FILE *f, const char *cmd)
{
	if (strcmp(cmd, "submit") == 0)
		fprintf(f, "usage: alignctl submit --ring FILE (--volume FILE.nrrd|.nii|phantom:KIND:N |\n"
		           "                        --volume FILE --raw NX,NY,NZ,TYPE |\n"
		           "                        --phantom KIND|ramp [--size N])\n"
		           "                        [--partition slab|cyclic] [--pad 0..3]\n"
		           "                        [--sampling S] [--mode M] [--light X,Y,Z]...\n"
		           "                        [--spacing SX,SY,SZ] [--ignore-orientation]\n"
		           "                        [--node I] [--timeout S] [--key FILE]\n"
		           "                        [--max-volume BYTES] [--window BYTES]\n"
		           "The pad slices are the ones the render options need (see render --help)\n"
		           "unless --pad says otherwise.  Raw files and most NRRD files are read a\n"
		           "window of z-planes at a time (--window, default 16M), never whole.\n");
	else if (strcmp(cmd, "status") == 0)
		fprintf(f, "usage: alignctl status --ring FILE [--checksums] [--node I] [--timeout S]\n"
		           "                      [--key FILE]\n"
		           "Per node: its volume (id and slab), yaw, bytes sent, and a saved volume\n"
		           "it cannot use (slab file missing, corrupt, truncated, of another volume).\n");
	else
		fprintf(f, "usage: alignctl align --ring FILE --angles FILE|- [--checksums]\n"
		           "                       [--node I] [--timeout S] [--key FILE]\n"
		           "       alignctl align --local --nodes P (volume options as for submit)\n"
		           "                       --angles FILE|- [--checksums]\n"
		           "Each angle prints its rounds, messages, bytes over all links and on the\n"
		           "busiest link, then per node the bytes it sent right and left (and with\n"
		           "--checksums the CRC-32 of its owned cells).\n");
}

/* Where an option means something: the command, and align's mode. */
enum { C_SUBMIT = 1, C_STATUS = 2, C_ARING = 4, C_ALOCAL = 8, C_ALIGN = C_ARING | C_ALOCAL };

/* The C_* where option val c means something: the ring's options on a
 * ring, every volume, layout and render option where a volume is laid out
 * (submit, align --local). */
static unsigned option_fits(int c)
{
	switch (c) {
	case 'c': return C_STATUS | C_ALIGN;
	case 'l': case 'a': return C_ALIGN;
	case 'p': return C_ALOCAL;
	case 'r': case 'k': case 'n': case 't': return C_SUBMIT | C_STATUS | C_ARING;
	default: return C_SUBMIT | C_ALOCAL;
	}
}

/* "--OPT is for WHERE" of option o given in context ctx, where it does
 * not fit, as a usage error. */
static int misplaced(const char *cmd, unsigned ctx, const struct option *o)
{
	static const struct { unsigned bits; const char *name; } place[] = {
		{C_SUBMIT, "submit"}, {C_STATUS, "status"}, {C_ALIGN, "align"},
		{C_ARING, "align --ring"}, {C_ALOCAL, "align --local"},
	};
	unsigned fits = option_fits(o->val), n = 0;
	const char *at[5];
	if (ctx & C_ALIGN) /* align's other mode */
		at[n++] = fits & C_ARING ? "--ring" : "--local";
	for (size_t i = 0; !(ctx & C_ALIGN) && i < sizeof place / sizeof place[0]; i++)
		if ((fits & place[i].bits) == place[i].bits) {
			at[n++] = place[i].name;
			fits &= ~place[i].bits;
		}
	char where[80] = "";
	for (unsigned i = 0, len = 0; i < n; i++, len = (unsigned)strlen(where))
		snprintf(where + len, sizeof where - len, "%s%s", !i ? "" : i + 1 == n ? " and " : ", ",
		         at[i]);
	const char *why = o->val == 'p' ? ": a ring has as many nodes as its file lists"
	                  : ctx == C_ARING ? ": --ring aligns the ring's volume (submit sends one)"
	                  : "";
	return cli_usage(cmd, "%s: --%s is for %s%s", cmd, o->name, where, why);
}

/* GO, or the exit code the command ends with (--help: CLI_OK). */
enum { GO = -1 };
static int parse(const char *cmd, int argc, char **argv, ropts *o)
{
	memset(o, 0, sizeof *o);
	o->node = -1;
	o->timeout = 30;
	o->window = VOLSRC_WINDOW;
	scene_defaults(&o->sc);
	static const struct option own[] = {
		{"help", no_argument, NULL, 'h'}, {"checksums", no_argument, NULL, 'c'},
		{"local", no_argument, NULL, 'l'}, {"ring", required_argument, NULL, 'r'},
		{"key", required_argument, NULL, 'k'}, {"angles", required_argument, NULL, 'a'},
		{"node", required_argument, NULL, 'n'}, {"timeout", required_argument, NULL, 't'},
		{"nodes", required_argument, NULL, 'p'}, {"pad", required_argument, NULL, 'P'},
		{"partition", required_argument, NULL, 'q'}, {"spacing", required_argument, NULL, 's'},
		{"window", required_argument, NULL, 'w'},
		{NULL, 0, NULL, 0},
	};
	enum { KEY = 256 }; /* the render options: scene key i is KEY + i */
	struct option lo[48];
	size_t n = cli_opt_add(lo, 0, 48, own);
	scene_options(lo, cli_opt_add(lo, n, 48, volsrc_options), 48, SCENE_RENDER, KEY);
	unsigned char seen[48] = {0};
	cli_getopt g = CLI_GETOPT(argc, argv, lo, cmd, cmd, NULL);
	for (int c; (c = cli_opt_next(&g)) != CLI_OPT_END;) {
		const char *v = g.arg;
		if (g.index >= 0)
			seen[g.index] = 1;
		int r = volsrc_option(c, v, &o->volume, &o->raw, &o->phantom, &o->size, &o->read_flags);
		size_t sz;
		char msg[256];
		if (r < 0 || c == CLI_OPT_BAD)
			return CLI_USAGE;
		if (r)
			continue;
		if (c >= KEY && c < VOLSRC_OPT) {
			if (scene_set(&o->sc, scene_keys[c - KEY].name, v, NULL, msg, sizeof msg))
				return cli_usage(cmd, "%s", msg);
			continue;
		}
		const char *want = NULL; /* what a bad value should have been */
		switch (c) {
		case 'h': usage(stdout, cmd); return CLI_OK;
		case 'c': o->checksums = 1; continue;
		case 'l': o->local = 1; continue;
		case 'r': o->ring = v; continue;
		case 'k': o->key = v; continue;
		case 'a': o->angles = v; continue;
		case 'n':
			if (cli_parse_size(v, &sz) == 0 && sz < RING_MAX_NODES) {
				o->node = (int)sz;
				continue;
			}
			snprintf(msg, sizeof msg, "a node index, 0..%d", RING_MAX_NODES - 1);
			want = msg;
			break;
		case 't':
			if (cli_parse_size(v, &o->timeout) == 0 && o->timeout > 0 && o->timeout <= 86400)
				continue;
			want = "a whole number of seconds, 1..86400";
			break;
		case 'p':
			if (cli_parse_size(v, &o->nodes) == 0 && o->nodes)
				continue;
			want = "a whole number of nodes, 1 up to the volume's x size";
			break;
		case 'P':
			if (cli_parse_size(v, &o->pad) == 0 && o->pad <= 3) {
				o->pad_set = 1;
				continue;
			}
			want = "a whole number of pad slices, 0..3";
			break;
		case 'w':
			if (align__parse_bytes(v, &o->window) == 0 && o->window > 0)
				continue;
			want = "bytes above 0, with a K, M or G suffix or none";
			break;
		case 'q':
			if (!strcmp(v, "slab") || !strcmp(v, "cyclic")) {
				o->partition = strcmp(v, "cyclic") == 0 ? ALIGN_PART_CYCLIC : ALIGN_PART_SLAB;
				continue;
			}
			want = "slab or cyclic";
			break;
		default:
			if (cli_parse_reals(v, o->spacing, 3) == 3 && o->spacing[0] > 0 &&
			    o->spacing[1] > 0 && o->spacing[2] > 0)
				continue;
			want = "three positive numbers SX,SY,SZ";
			break;
		}
		return cli_usage(cmd, "%s: --%s '%s': want %s", cmd, lo[g.index].name, v, want);
	}
	int align = strcmp(cmd, "align") == 0;
	if (align && !!o->ring + o->local != 1)
		return cli_usage(cmd, "align: say one of --local, --ring FILE");
	if (!o->ring && !o->local)
		return cli_usage(cmd, "%s: --ring FILE is required", cmd);
	unsigned ctx = align ? (o->local ? C_ALOCAL : C_ARING)
	                     : strcmp(cmd, "submit") == 0 ? C_SUBMIT : C_STATUS;
	for (size_t i = 0; lo[i].name; i++)
		if (seen[i] && !(option_fits(lo[i].val) & ctx))
			return misplaced(cmd, ctx, &lo[i]);
	if (!o->pad_set) {
		int pad = align_render_pad(&o->sc.opts);
		if (pad < 0)
			return cli_usage(cmd, "render options: %s", align_strerror(pad));
		o->pad = (size_t)pad;
	}
	return GO;
}

static int open_ring(const ropts *o, ringclient *c)
{
	return ring_connect(o->ring, o->key, o->node, o->timeout, c);
}

static void progress(size_t done, size_t total)
{
	int w = 40, filled = (int)(done * (size_t)w / (total ? total : 1));
	fprintf(stderr, "\rsubmit [%.*s%*s] %3zu%%", filled,
	        "########################################", w - filled, "",
	        done * 100 / (total ? total : 1));
	if (done == total)
		fputc('\n', stderr);
}

_Static_assert(VT_U32 == ALIGN_WIRE_U32, "volsrc.h's u32 is the wire's");

/* The slots node record r owns: a range of a slab, every nodes-th slot
 * of a cyclic partition. */
static void print_slots(FILE *f, const align_node_report *r)
{
	uint32_t a = r->owned_first, n = r->owned, step = r->nodes ? r->nodes : 1;
	if (!(r->flags & ALIGN_NODE_CYCLIC) || n < 2) {
		fprintf(f, "slots %u..%u (%u owned, %u held)", a, a + n - (n ? 1 : 0), n, r->held);
		return;
	}
	if (n <= 3)
		for (uint32_t i = 0; i < n; i++)
			fprintf(f, "%s%u", i ? ", " : "slots ", a + i * step);
	else
		fprintf(f, "slots %u, %u, ..., %u", a, a + step, a + (n - 1) * step);
	fprintf(f, " (%u owned, one in %u; %u held)", n, step, r->held);
}

/* GO when o names one volume (--volume or --phantom), else the usage
 * error of cmd, said as what. */
static int one_volume(const char *cmd, const char *what, const ropts *o)
{
	if (!o->volume && !o->phantom)
		return cli_usage(cmd, "%s: %s", what, volsrc_missing);
	if (o->volume && o->phantom)
		return cli_usage(cmd, "%s: --volume and --phantom: give one", what);
	return GO;
}

static void print_nodes(FILE *f, const align_msg *m, int crc)
{
	for (uint32_t j = 0; j < m->u.report.count; j++) {
		align_node_report r;
		align_wire_record_get(m->u.report.records + (size_t)j * ALIGN_WIRE_RECORD, &r);
		fprintf(f, "  node %u ", r.index);
		print_slots(f, &r);
		if (crc)
			fprintf(f, " crc 0x%08x", r.crc);
		fprintf(f, "\n");
	}
}

typedef struct sender {
	ringclient *c;
	size_t nx, nz, planes; /* planes whose every row went */
	size_t sent;           /* pieces sent */
	int tty;
} sender;

/* Deflate is tried on one piece in PROBE, and on the others only while
 * the last try paid: incompressible volumes cost a sixteenth of the
 * attempts, and the client keeps up with its link. */
#define PROBE 16

/* One piece of a slice as a SLICE message. */
static int send_piece(void *ctx, size_t x, size_t z0, size_t rows, const void *data,
                      size_t bytes)
{
	sender *sd = ctx;
	ringclient *c = sd->c;
	align_msg s = {.type = ALIGN_MSG_SLICE}, r;
	s.u.slice.x = (uint32_t)x;
	s.u.slice.z = (uint32_t)z0;
	s.u.slice.data = data;
	s.u.slice.len = bytes;
	int probe = sd->sent++ % PROBE == 0;
	if (probe)
		c->zmin = ALIGN_WIRE_ZMIN;
	if (rc_send(c, &s)) {
		/* The entry may have said why before it let go: say that. */
		char lost[sizeof c->err];
		snprintf(lost, sizeof lost, "%s", c->err);
		if (rc_recv(c, &r, 200) == 0 && r.type == ALIGN_MSG_ERROR)
			cli_error("submit: %s", r.u.error.text);
		else
			cli_error("submit: slice %zu rows %zu..: %s", x, z0, lost);
		return -1;
	}
	/* The ring answers mid-stream only to refuse: stop at once. */
	if (rc_pending(c)) {
		if (rc_recv(c, &r, -1) == 0 && r.type == ALIGN_MSG_ERROR)
			cli_error("submit: %s", r.u.error.text);
		else
			cli_error("submit: %s", c->err[0] ? c->err : "unexpected message");
		return -1;
	}
	if (probe && c->last_len >= bytes)
		c->zmin = 0; /* it did not pay */
	if (x + 1 == sd->nx && sd->tty)
		progress(sd->planes += rows, sd->nz);
	return 0;
}

int ring_submit(ringclient *c, volsrc *v, size_t window, int partition, unsigned pad,
                const double spacing[3], FILE *out)
{
	align_msg m = {.type = ALIGN_MSG_SUBMIT_BEGIN}, r;
	m.u.submit.nx = (uint32_t)v->nx;
	m.u.submit.ny = (uint32_t)v->ny;
	m.u.submit.nz = (uint32_t)v->nz;
	m.u.submit.voxel_bytes = (uint32_t)v->vb;
	m.u.submit.vtype = (uint32_t)v->vtype;
	m.u.submit.partition = (uint32_t)partition;
	m.u.submit.pad = pad;
	memcpy(m.u.submit.spacing, spacing && spacing[0] > 0 ? spacing : v->spacing,
	       sizeof m.u.submit.spacing);
	if (rc_send(c, &m) || rc_expect_report(c, m.id, ALIGN_OP_SUBMIT, &r, -1)) {
		cli_error("submit: %s", c->err);
		return CLI_FAIL;
	}
	sender sd = {c, v->nx, v->nz, 0, 0, isatty(STDERR_FILENO)};
	int rc = volsrc_pieces(v, window, VOLSRC_PIECE, send_piece, &sd);
	c->zmin = ALIGN_WIRE_ZMIN;
	if (rc)
		return CLI_FAIL;
	align_msg e = {.type = ALIGN_MSG_SUBMIT_END};
	e.u.end.slices = (uint32_t)v->nx;
	int got = rc_send(c, &e) ? -1 : rc_expect_report(c, e.id, ALIGN_OP_SUBMIT, &r, -1);
	if (got == -2) { /* the ring said why: the old volume stays */
		cli_error("submit: %s", c->err);
		return CLI_FAIL;
	}
	if (got) { /* the ring may have switched before the entry went: only it knew */
		cli_error("submit: %s: the entry node went before it answered, so whether the ring "
		          "switched to the new volume is unknown ('alignctl status' shows each "
		          "node's volume id)", c->err);
		return CLI_FAIL;
	}
	if (out) {
		fprintf(out, "submitted %zux%zux%zu %s to %u nodes (%u pad slices)\n", v->nx, v->ny,
		        v->nz, volsrc_type_name(v->vtype), c->nodes, pad);
		print_nodes(out, &r, 1);
	}
	return CLI_OK;
}

int cmd_submit(int argc, char **argv)
{
	ropts o;
	int rc;
	if ((rc = parse("submit", argc, argv, &o)) != GO)
		return rc;
	if ((rc = one_volume("submit", "submit", &o)) != GO)
		return rc;
	volsrc v;
	if (volsrc_open(&v, o.volume, o.raw, o.phantom, o.size, o.read_flags))
		return CLI_FAIL;
	ringclient c;
	if ((rc = open_ring(&o, &c)) == 0) {
		rc = ring_submit(&c, &v, o.window, o.partition, (unsigned)o.pad, o.spacing, stdout);
		rc_close(&c);
	}
	volsrc_close(&v);
	return rc;
}

/* Why a node cannot use the volume it saved, in a word or two. */
static const char *store_problem(int code)
{
	switch (code) {
	case ALIGN_EIO: return "slab file missing or unreadable";
	case ALIGN_ECHECKSUM: return "slab file corrupt (checksum)";
	case ALIGN_ETRUNCATED: return "slab file truncated";
	case ALIGN_EMISMATCH: return "slab file of another volume, node or ring";
	case ALIGN_EFORMAT: return "slab file malformed";
	case ALIGN_EUNSUPPORTED: return "a saved file is no regular file (a FIFO, a device)";
	default: return align_strerror(code);
	}
}

int cmd_status(int argc, char **argv)
{
	ropts o;
	int rc;
	if ((rc = parse("status", argc, argv, &o)) != GO)
		return rc;
	ringclient c;
	if ((rc = open_ring(&o, &c)) != 0)
		return rc;
	align_msg m = {.type = ALIGN_MSG_STATUS}, r;
	m.u.status.flags = o.checksums ? ALIGN_WIRE_WANT_CRC : 0;
	if (rc_send(&c, &m) || rc_expect_report(&c, m.id, ALIGN_OP_STATUS, &r, -1)) {
		cli_error("status: %s", c.err);
		rc_close(&c);
		return CLI_FAIL;
	}
	for (uint32_t j = 0; j < r.u.report.count; j++) {
		align_node_report n;
		align_wire_record_get(r.u.report.records + (size_t)j * ALIGN_WIRE_RECORD, &n);
		printf("node %u: ", n.index);
		if (n.flags & ALIGN_NODE_VOLUME) {
			printf("volume %ux%ux%u, ", n.nx, n.ny, n.nz);
			print_slots(stdout, &n);
			printf(", yaw %g (sector %d)", n.yaw, n.sector);
		} else if (!n.store && !n.volume)
			printf("no volume, none saved (submit one)");
		else
			printf("no volume");
		if (n.volume)
			printf(", id %016llx", (unsigned long long)n.volume);
		if (n.store)
			printf(", saved volume unusable: %s", store_problem(n.store));
		printf(", sent right %llu left %llu bytes, up %.1f s%s",
		       (unsigned long long)n.sent[0], (unsigned long long)n.sent[1],
		       (double)n.uptime_ms / 1000, n.flags & ALIGN_NODE_BUSY ? ", busy" : "");
		if (o.checksums && (n.flags & ALIGN_NODE_VOLUME))
			printf(", crc 0x%08x", n.crc);
		printf("\n");
	}
	rc_close(&c);
	return CLI_OK;
}

/* Angle lines: yaw [pitch [roll]], '#' comments. */
static int next_angle(FILE *f, const char *name, unsigned *line, double *yaw)
{
	char buf[ALIGN_ANGLE_LINE_MAX + 2];
	size_t len;
	int more;
	while ((more = cli_read_line(f, buf, sizeof buf, &len)) != 0) {
		++*line;
		align_view_angles a;
		align_error e = {0, ""};
		int k = more < 0 ? ALIGN_ELIMIT : align_angles_parse_buf(buf, len, &a, &e);
		if (k < 0)
			return cli_error("%s:%u: %s", name, *line, k == ALIGN_ELIMIT ?
			                 "line too long" : e.msg), -1;
		if (k == 0)
			continue;
		*yaw = a.yaw; /* pitch and roll matter once frames are rendered */
		return 1;
	}
	return 0;
}

typedef struct tally {
	uint64_t rounds, messages, bytes, link_max;
} tally;

static void print_angle(double yaw, const tally *t)
{
	printf("yaw %g rounds %llu messages %llu bytes %llu link_max %llu\n", yaw,
	       (unsigned long long)t->rounds, (unsigned long long)t->messages,
	       (unsigned long long)t->bytes, (unsigned long long)t->link_max);
}

static void print_link(unsigned q, uint64_t right, uint64_t left, int crc, uint32_t c)
{
	printf("  node %u right %llu left %llu", q, (unsigned long long)right,
	       (unsigned long long)left);
	if (crc)
		printf(" crc 0x%08x", c);
	printf("\n");
}

static int align_ring(const ropts *o, FILE *f, const char *name)
{
	ringclient c;
	int rc = open_ring(o, &c);
	if (rc)
		return rc;
	unsigned line = 0;
	double yaw;
	while ((rc = next_angle(f, name, &line, &yaw)) == 1) {
		align_msg m = {.type = ALIGN_MSG_ALIGN}, r;
		m.u.align.yaw = yaw;
		m.u.align.flags = o->checksums ? ALIGN_WIRE_WANT_CRC : 0;
		if (rc_send(&c, &m) || rc_expect_report(&c, m.id, ALIGN_OP_ALIGN, &r, -1)) {
			cli_error("align %g: %s", yaw, c.err);
			rc_close(&c);
			return CLI_FAIL;
		}
		tally t = {0, 0, 0, 0};
		align_node_report n[RING_MAX_NODES];
		uint32_t count = r.u.report.count < RING_MAX_NODES ? r.u.report.count : RING_MAX_NODES;
		for (uint32_t j = 0; j < count; j++) {
			align_wire_record_get(r.u.report.records + (size_t)j * ALIGN_WIRE_RECORD, &n[j]);
			t.rounds = n[j].op_rounds;
			t.messages += n[j].op_messages;
			for (int d = 0; d < 2; d++) {
				t.bytes += n[j].op_sent[d];
				if (n[j].op_sent[d] > t.link_max)
					t.link_max = n[j].op_sent[d];
			}
		}
		print_angle(yaw, &t);
		for (uint32_t j = 0; j < count; j++)
			print_link(n[j].index, n[j].op_sent[0], n[j].op_sent[1], o->checksums, n[j].crc);
		fflush(stdout);
	}
	rc_close(&c);
	return rc < 0 ? CLI_FAIL : CLI_OK;
}

/* The walk of alignd's owned-cell CRC, over one slab of a dvol. */
static uint32_t slab_crc(const align_layout *l, const align_slab *s, unsigned q)
{
	uLong crc = crc32(0L, Z_NULL, 0);
	size_t side = align_layout_side(l);
	for (size_t h = 0; h < align_layout_owned(l, q); h++)
		for (size_t k = 0; k < side; k++)
			crc = crc32(crc, align_slab_cell(s, align_slab_held_slot(s, h), k),
			            (uInt)align_layout_cell_bytes(l));
	return (uint32_t)crc;
}

typedef struct loader {
	align_dvol *d;
	unsigned nodes;
	int rc;
} loader;

static int load_piece(void *ctx, size_t x, size_t z0, size_t rows, const void *data,
                      size_t bytes)
{
	loader *ld = ctx;
	for (unsigned q = 0; ld->rc == 0 && q < ld->nodes; q++)
		ld->rc = align_slab_load_rows(align_dvol_slab(ld->d, q), x, z0, rows, data, bytes);
	return ld->rc;
}

static int align_local(const ropts *o, FILE *f, const char *name)
{
	if (!o->nodes)
		return cli_usage("align", "--local needs --nodes P");
	int given = one_volume("align", "align --local", o);
	if (given != GO)
		return given;
	volsrc v;
	if (volsrc_open(&v, o->volume, o->raw, o->phantom, o->size, o->read_flags))
		return CLI_FAIL;
	if (volsrc_check_torus(v.name ? v.name : "the volume", v.nx, v.ny, v.nz, v.vb,
	                       (unsigned)o->nodes, o->partition)) {
		volsrc_close(&v);
		return CLI_FAIL;
	}
	align_layout_desc desc = {v.nx, v.ny, v.nz, v.vb, (unsigned)o->nodes, o->partition,
	                          (unsigned)o->pad};
	align_layout *l = NULL;
	align_dvol *d = NULL;
	uint64_t (*per)[2] = calloc(o->nodes, sizeof *per);
	int rc = align_layout_create(&l, &desc);
	if (rc == 0)
		rc = align_dvol_create(&d, l);
	/* Load piece by piece, as alignd does, instead of a whole volume. */
	for (unsigned q = 0; rc == 0 && q < o->nodes; q++)
		rc = align_slab_reset(align_dvol_slab(d, q));
	if (rc == 0 && !per)
		rc = ALIGN_ENOMEM;
	loader ld = {d, (unsigned)o->nodes, 0};
	if (rc == 0 && volsrc_pieces(&v, o->window, VOLSRC_PIECE, load_piece, &ld))
		rc = ld.rc ? ld.rc : ALIGN_EIO;
	unsigned line = 0;
	double yaw;
	int got = 0;
	while (rc == 0 && (got = next_angle(f, name, &line, &yaw)) == 1) {
		align_plan *p;
		align_stats st;
		if ((rc = align_plan_create_for(&p, l, align_dvol_yaw(d), yaw, 0)) != 0)
			break;
		rc = align_plan_count(p, l, &st);
		memset(per, 0, o->nodes * sizeof *per);
		for (size_t s = 0; o->nodes > 1 && s < align_plan_steps(p); s++)
			for (unsigned r = 1; r <= align_plan_step_rounds(p, s); r++)
				for (unsigned q = 0; q < o->nodes; q++)
					for (int k = 0; k < 2; k++)
						per[q][k] += align_slab_round_bytes(align_dvol_slab(d, q), p, s,
						                                    r, k ? -1 : 1);
		align_plan_destroy(p);
		if (rc == 0)
			rc = align_dvol_align(d, yaw, 0, NULL);
		if (rc)
			break;
		tally t = {st.ring_rounds, st.messages, st.bytes_moved, st.link_bytes};
		print_angle(yaw, &t);
		for (unsigned q = 0; q < o->nodes; q++)
			print_link(q, per[q][0], per[q][1], o->checksums,
			           slab_crc(l, align_dvol_slab(d, q), q));
	}
	char src[80];
	snprintf(src, sizeof src, "--phantom %s", o->phantom ? o->phantom : "");
	if (rc == ALIGN_ENODES && !l)
		cli_nodes_error("align", o->nodes, v.nx, o->volume ? o->volume : src);
	else if (rc)
		cli_align_error(rc, "align --local");
	free(per);
	align_dvol_destroy(d);
	align_layout_destroy(l);
	volsrc_close(&v);
	return rc || got < 0 ? CLI_FAIL : CLI_OK;
}

int cmd_align(int argc, char **argv)
{
	ropts o;
	int rc;
	if ((rc = parse("align", argc, argv, &o)) != GO)
		return rc;
	if (!o.angles)
		return cli_usage("align", "--angles FILE|- is required");
	FILE *f = strcmp(o.angles, "-") == 0 ? stdin : fopen(o.angles, "r");
	if (!f)
		return cli_error("%s: cannot open", o.angles);
	rc = o.local ? align_local(&o, f, o.angles) : align_ring(&o, f, o.angles);
	if (f != stdin)
		fclose(f);
	return rc;
}
