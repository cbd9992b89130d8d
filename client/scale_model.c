/*
 * The scaling model (scale.h): seconds per frame for incremental alignment
 * (ours, as alignd runs it), the three-pass shear, and sort-last rendering
 * with binary-swap or radix-k compositing, all on the same frames and the
 * same machines.  Every term is a count times a calibrated cost:
 *
 *   alpha  one message latency (calib round_us): a ring round, a hop, a
 *          compositing message; the same software on every link speed
 *   beta   seconds per byte on the busiest link: the slower of the link's
 *          rate and what this machine's TCP stack moved on loopback
 *   gamma  one 'over' of two pixels (ns_composite)
 *
 * Counts that depend on the geometry come from the library: alignment's
 * rounds and bytes from its plans, the shear's from ALIGN_ALGO_SHEAR3,
 * base-image and frame sizes from align_base_geometry() and
 * align_frame_default_size().  Nothing here measures anything.
 */
#include <math.h>
#include <string.h>
#include "cli.h"
#include "scale.h"

const char *scale_algo_name(int algo)
{
	static const char *const names[SCALE_NALGO] = {"align", "shear3", "bswap", "radixk"};
	return algo >= 0 && algo < SCALE_NALGO ? names[algo] : NULL;
}

/* Frame i (1-based) of the turn is at i * step degrees. */
int scale_frames_of(size_t n, const scale_params *pp, scale_frames *fr)
{
	memset(fr, 0, sizeof *fr);
	fr->n = n;
	fr->frames = (size_t)floor(45.0 / pp->step + 1e-9);
	if (fr->frames == 0)
		return ALIGN_EINVAL;
	align_volume v = {.nx = n, .ny = n, .nz = n, .type = ALIGN_U8, .sx = 1, .sy = 1, .sz = 1};
	size_t w, h;
	int rc = align_frame_default_size(&v, &w, &h);
	if (rc)
		return rc;
	fr->pixels = (double)w * (double)h;
	for (size_t i = 1; i <= fr->frames; i++) {
		align_view_angles va = {(double)i * pp->step, 0, 0};
		align_base_geom g;
		if ((rc = align_base_geometry(&v, &va, &g)) != 0)
			return rc;
		fr->base_rays += (double)g.nu * (double)g.nv / (double)fr->frames;
	}
	return 0;
}

int scale_count(const scale_params *pp, const scale_frames *fr, unsigned nodes,
                scale_counts *ct)
{
	memset(ct, 0, sizeof *ct);
	ct->nodes = nodes;
	double k = (double)fr->frames;
	for (size_t i = 1; i <= fr->frames; i++) {
		double to = (double)i * pp->step;
		align_stats a, s;
		int rc = align_model_step(ALIGN_ALGO_ALIGN, fr->n, nodes, to - pp->step, to, &a);
		if (rc == 0)
			rc = align_model_step(ALIGN_ALGO_SHEAR3, fr->n, nodes, 0, to, &s);
		if (rc)
			return rc;
		ct->align_rounds += (a.messages ? (double)a.ring_rounds : 0) / k;
		ct->align_bytes += (double)a.bytes_moved * pp->voxel_bytes / k;
		ct->align_link += (double)a.link_bytes * pp->voxel_bytes / k;
		/* A step copies each cell of a moving plane about once, however far
		 * it moves (runs are ring buffers): cells of moving planes. */
		ct->align_local += (double)a.long_shifts * (double)fr->n * (double)fr->n / k;
		ct->shear_rounds += (s.messages ? (double)s.ring_rounds : 0) / k;
		ct->shear_link += (double)s.link_bytes * pp->voxel_bytes / k;
	}
	return 0;
}

typedef struct env {
	double alpha, beta, gamma;
	double par, serial; /* processors the nodes have together, and one */
	unsigned p;
} env;

/* Collect P pieces of `bytes` in all at one node over its link: P - 1
 * messages in turn.  Sort-last's gather. */
static double gather(const env *e, double bytes, unsigned pieces)
{
	if (pieces < 2)
		return 0;
	return (pieces - 1) * (e->alpha + bytes / pieces * e->beta);
}

/* Tiles the entry's busiest link carries: each goes the shorter way round
 * the ring (ties go right), so the P/2 nodes nearest on the entry's left
 * come in through its left link and the (P - 1)/2 others through its
 * right one, both at once (node__tile_dir). */
static unsigned ring_tiles(unsigned p)
{
	return p / 2;
}

/* Ours, and the shear (which shares the ring, the tiles and the display,
 * and differs in what moves voxels): the view goes round the ring (P - 1
 * hops), the volume moves, every node casts its rays and its tile goes to
 * the entry the shorter way, store and forward: the entry's two links
 * take the tiles at once, P/2 of them in turn on the busier. */
static void ring_algo(const env *e, double rounds, double link, double base_bytes,
                      scale_cost *o)
{
	unsigned p = e->p, t = ring_tiles(p);
	double tile = base_bytes / p;
	o->rounds = rounds;
	o->hops = rounds + (p - 1) + t;
	o->comm = (p - 1) * e->alpha + rounds * e->alpha + link * e->beta +
	          t * (e->alpha + tile * e->beta);
	o->link_bytes = link + t * tile;
}

/* One round of radix-k with radix k on a piece of `bytes` and `pix`
 * pixels: k - 1 messages of a k-th each in turn through the node's link,
 * compositing of each overlapped with receiving the next (Peterka et al.
 * 2009); k = 2 is a binary-swap round.  Adds its parts to comm, comp. */
static void radix_round(const env *e, unsigned k, double bytes, double pix, double *comm,
                        double *comp)
{
	double t = e->alpha + bytes / k * e->beta, c = pix / k * e->gamma;
	*comm += (k - 1) * t;
	*comp += c + (k - 2) * (c > t ? c - t : 0);
}

/* The cheapest ordered factorisation of p (factors >= 2) for radix-k on a
 * piece of bytes/pix, given comm + comp so far: into best (*nbest factors),
 * *bcomm, *bcomp. */
static void radix_search(const env *e, unsigned p, double bytes, double pix,
                         unsigned *cur, unsigned depth, unsigned *best, unsigned *nbest,
                         double *bcomm, double *bcomp, double comm, double comp)
{
	if (p == 1) {
		if (comm + comp < *bcomm + *bcomp) {
			*bcomm = comm, *bcomp = comp;
			memcpy(best, cur, depth * sizeof *cur);
			*nbest = depth;
		}
		return;
	}
	for (unsigned k = 2; k <= p && depth < 32; k++) {
		if (p % k)
			continue;
		double c1 = comm, c2 = comp;
		radix_round(e, k, bytes, pix, &c1, &c2);
		cur[depth] = k;
		radix_search(e, p / k, bytes / k, pix / k, cur, depth + 1, best, nbest, bcomm, bcomp,
		             c1, c2);
	}
}

static void sort_last(const env *e, const scale_frames *fr, const scale_params *pp, int radix,
                      scale_cost *o)
{
	unsigned p = e->p;
	double img = fr->pixels * pp->pixel_bytes, pix = fr->pixels;
	double comm = 0, comp = 0, lb = 0;
	unsigned pieces = p;
	/* The view reaches every node down a binary tree. */
	double bcast = p > 1 ? ceil(log2((double)p)) : 0;
	o->hops = bcast;
	comm += bcast * e->alpha;
	if (!radix) {
		/* Binary swap on the largest power of two; the others first hand
		 * their whole image to a partner (one more round). */
		unsigned q = 1;
		while (2 * q <= p)
			q *= 2;
		if (q < p) {
			/* a "half" of twice the image: all of it */
			radix_round(e, 2, 2 * img, 2 * pix, &comm, &comp);
			lb += img;
			o->rounds++;
		}
		for (unsigned s = q; s > 1; s /= 2) {
			double piece = img * s / q;
			radix_round(e, 2, piece, pix * s / q, &comm, &comp);
			lb += piece / 2;
			o->rounds++;
		}
		pieces = q;
	} else if (p > 1) {
		unsigned cur[32], best[32], nb = 0;
		double bc = INFINITY, bp = 0;
		radix_search(e, p, img, pix, cur, 0, best, &nb, &bc, &bp, 0, 0);
		comm += bc;
		comp += bp;
		double piece = img;
		size_t len = 0;
		for (unsigned i = 0; i < nb; i++) {
			lb += piece * (best[i] - 1) / best[i];
			piece /= best[i];
			o->hops += best[i] - 1;
			int w = snprintf(o->radix + len, sizeof o->radix - len, "%s%u", i ? "x" : "",
			                 best[i]);
			len += w > 0 && (size_t)w < sizeof o->radix - len ? (size_t)w : 0;
		}
		o->rounds = nb;
	} else {
		snprintf(o->radix, sizeof o->radix, "1");
	}
	if (!radix)
		o->hops += o->rounds;
	o->hops += pieces > 1 ? pieces - 1 : 0;
	comm += gather(e, img, pieces);
	lb += pieces > 1 ? img * (pieces - 1) / pieces : 0;
	o->comm = comm;
	o->composite = comp;
	o->link_bytes = lb;
}

void scale_predict(const scale_calib *c, const scale_params *pp, const scale_frames *fr,
                   const scale_counts *ct, const scale_link *link,
                   scale_cost out[SCALE_NALGO])
{
	unsigned p = ct->nodes;
	double wire = link->gbps > 0 ? 8.0 / (link->gbps * 1e9) : 0;
	double share = link->cores > 0 ? link->cores : (double)p;
	env e = {c->round_us * 1e-6, fmax(wire, 1.0 / (c->tcp_mbps * 1e6)), c->ns_composite * 1e-9,
	         fmin((double)p, share), fmin(1, share), p};
	double n3 = (double)fr->n * fr->n * fr->n;
	double render = c->samples_per_voxel * n3 * c->ns_sample * 1e-9 / e.par;
	/* The view comes in and the frame goes out over a link like the others;
	 * the client then decodes and writes it. */
	double display = 2 * e.alpha +
	                 fr->pixels * (pp->frame_bytes * e.beta + c->ns_client * 1e-9 / e.serial);
	double base_bytes = fr->base_rays * pp->pixel_bytes;
	for (int a = 0; a < SCALE_NALGO; a++) {
		scale_cost *o = &out[a];
		memset(o, 0, sizeof *o);
		o->render = render;
		o->display = display;
		switch (a) {
		case SCALE_ALIGN:
			o->local = ct->align_local * c->ns_local * 1e-9 / e.par;
			o->warp = fr->pixels * c->ns_warp * 1e-9 / e.serial;
			ring_algo(&e, ct->align_rounds, ct->align_link, base_bytes, o);
			o->plan_bytes = ct->align_bytes;
			o->plan_link_bytes = ct->align_link;
			break;
		case SCALE_SHEAR3:
			/* Three resampling passes over every voxel; rays then run along
			 * an axis of the rotated volume: its image needs no warp. */
			o->local = 3 * n3 * c->ns_resample * 1e-9 / e.par;
			ring_algo(&e, ct->shear_rounds, ct->shear_link, base_bytes, o);
			break;
		default:
			sort_last(&e, fr, pp, a == SCALE_RADIXK, o);
			break;
		}
		o->total = o->render + o->local + o->comm + o->composite + o->warp + o->display;
	}
}
