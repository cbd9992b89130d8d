/*
 * alignd's node_store (node.h): the volume in the data directory, so that
 * nothing is lost when a node dies:
 * after a submit every node keeps its slab in the initial state
 * (align_slab_save) and, beside it, a small checksummed state file with
 * the volume's id, geometry, type and spacing.  At start-up and after
 * every ring failure a node takes its slab back from there, at yaw 0 -- so
 * every node of the ring starts again from the same, known state and the
 * next view aligns from it; no client uploads again.  A file that is
 * missing, damaged or of another volume or ring is named in the node's
 * status and never rendered from.
 *
 * A submit writes alignd.slab.new and alignd.volume.new beside them, each
 * synced before it takes its name, and its commit renames the slab, then
 * the state file, over the old ones: at every moment the saved volume is
 * the old one or the new one.  The slab is written as the submit fills
 * it (fill): each time a window of z-planes is complete here, those
 * planes go to alignd.slab.new.tmp and their writeback starts, so the
 * prepare is left with the header, one sync and the small state file --
 * the disk works while the network does.  A restart between the two
 * renames finds the new state file alone with its slab in place and
 * finishes the commit.  A complete prepared pair whose commit never came
 * stays until the next submit, or until the abort that the submit's origin
 * sends round after a failure before its commit: the node commits it when
 * the ring shows the volume committed elsewhere (node_store.c).  A
 * temporary file (a crash mid-submit) is removed at the next start.
 *
 * State file, 96 bytes, big-endian: magic "ALNVOL1\n", u32 node, nodes,
 * ring id, the slab file's data CRC; u64 volume id; u32 nx, ny, nz, voxel
 * bytes, type, partition, pad, reserved; f64 spacing x, y, z; u32 the slab
 * file's header CRC, CRC-32 of the 92 bytes before it.  The slab file's
 * two CRCs bind it to this volume: another slab of the same geometry is
 * refused.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>
#include "../lib/rawio_int.h" /* align__fopen_regular */
#include "byteorder.h"
#include "log.h"
#include "store.h"

#define STATE 96
static const char magic[8] = {'A', 'L', 'N', 'V', 'O', 'L', '1', '\n'};

static void path(const store *n, const char *name, char *buf, size_t len)
{
	snprintf(buf, len, "%s/%s", n->dir, name);
}

static uint32_t crc(const unsigned char *p, size_t len)
{
	return (uint32_t)crc32(crc32(0L, Z_NULL, 0), p, (uInt)len);
}

/* The data and header CRC-32s a slab file's header ends with (lib/slabfile.c:
 * little-endian, at bytes 72 and 76). */
static int slab_crcs(const char *sp, uint32_t crcs[2])
{
	unsigned char h[80];
	int rc;
	FILE *f = align__fopen_regular(sp, "slab file", &rc, NULL);
	size_t got = f ? fread(h, 1, sizeof h, f) : 0;
	if (f)
		fclose(f);
	if (got != sizeof h)
		return -1;
	for (int k = 0; k < 2; k++)
		crcs[k] = (uint32_t)h[72 + 4 * k] | (uint32_t)h[73 + 4 * k] << 8 |
		          (uint32_t)h[74 + 4 * k] << 16 | (uint32_t)h[75 + 4 * k] << 24;
	return 0;
}

/* The slab and state files: the saved volume's, or (prepared) those of a
 * volume being submitted, which become the saved ones at its commit. */
static void paths(const store *n, int prepared, char sp[1100], char vp[1100])
{
	path(n, prepared ? "alignd.slab.new" : "alignd.slab", sp, 1100);
	path(n, prepared ? "alignd.volume.new" : "alignd.volume", vp, 1100);
}

/* Renames in the data directory are on the disk once this returns. */
static int sync_dir(const store *n)
{
	int fd = open(n->dir, O_RDONLY | O_DIRECTORY);
	int rc = fd >= 0 && fsync(fd) == 0 ? 0 : -1;
	if (fd >= 0)
		close(fd);
	return rc;
}

/* The state file of a volume (see above) at vp, via vp.tmp, synced. */
static int write_state(const store *n, const char *vp, const align_layout *l,
                       const align_volume *info, uint64_t id, const uint32_t sc[2],
                       char *why, size_t len)
{
	const align_layout_desc *d = align_layout_desc_of(l);
	unsigned char h[STATE] = {0};
	char tmp[1110];
	memcpy(h, magic, 8);
	be32_put(h + 8, n->q);
	be32_put(h + 12, n->p);
	be32_put(h + 16, n->ring_id);
	be32_put(h + 20, sc[0]);
	be64_put(h + 24, id);
	const uint32_t u[7] = {(uint32_t)d->nx, (uint32_t)d->ny, (uint32_t)d->nz,
	                       (uint32_t)d->voxel_bytes, (uint32_t)info->type,
	                       (uint32_t)d->partition, d->pad};
	for (int i = 0; i < 7; i++)
		be32_put(h + 32 + 4 * i, u[i]);
	const double sp3[3] = {info->sx, info->sy, info->sz};
	for (int i = 0; i < 3; i++) {
		uint64_t v;
		memcpy(&v, &sp3[i], sizeof v);
		be64_put(h + 64 + 8 * i, v);
	}
	be32_put(h + 88, sc[1]);
	be32_put(h + 92, crc(h, 92));
	snprintf(tmp, sizeof tmp, "%s.tmp", vp);
	FILE *f = fopen(tmp, "wb");
	int ok = f && fwrite(h, 1, STATE, f) == STATE && fflush(f) == 0 && fsync(fileno(f)) == 0;
	int e = errno;
	if (f && fclose(f) != 0 && ok) {
		ok = 0;
		e = errno;
	}
	if (ok && rename(tmp, vp) != 0) {
		ok = 0;
		e = errno;
	}
	if (!ok) {
		remove(tmp);
		snprintf(why, len, "%.150s: %s", ok ? vp : tmp, strerror(e));
		return ALIGN_EIO;
	}
	return 0;
}

/* The slab file of a submit being written as it fills, closed and removed. */
static void fill_stop(store *n)
{
	align_slab_save_cancel(n->file);
	n->file = NULL;
	n->filling = NULL;
	n->fill_code = 0;
}

/* Planes below planes of s, a slab being submitted, are complete: into
 * alignd.slab.new.tmp with them, as they come, rather than all at the
 * prepare.  A failure is kept for the prepare to give. */
static void fill(void *ctx, const align_slab *s, size_t planes)
{
	store *n = ctx;
	char sp[1100], vp[1100];
	align_error e = {0, ""};
	if (s != n->filling) {
		fill_stop(n);
		n->filling = s;
		paths(n, 1, sp, vp);
		n->fill_code = align_slab_save_begin(&n->file, s, sp, &e);
	}
	if (!n->fill_code && (n->fill_code = align_slab_save_planes(n->file, planes, &e)) != 0)
		n->file = NULL; /* gone with the error */
	if (n->fill_code && e.msg[0])
		snprintf(n->fill_why, sizeof n->fill_why, "%s", e.msg);
}

/* The slab file of s: what fill began finished, or the whole of it now. */
static int save_slab(store *n, const align_slab *s, const char *sp, char *why, size_t len)
{
	align_error e = {0, ""};
	int rc;
	if (s == n->filling && n->fill_code) {
		snprintf(why, len, "%s", n->fill_why);
		rc = n->fill_code;
	} else if (s == n->filling) {
		rc = align_slab_save_end(n->file, &e);
		n->file = NULL;
	} else {
		rc = align_slab_save(s, sp, &e);
	}
	if (rc && e.msg[0])
		snprintf(why, len, "%s", e.msg);
	fill_stop(n);
	return rc;
}

static int prepare(void *ctx, const align_layout *l, const align_slab *s,
                   const align_volume *info, uint64_t id, char *why, size_t len)
{
	store *n = ctx;
	char sp[1100], vp[1100];
	uint32_t sc[2];
	paths(n, 1, sp, vp);
	int rc = save_slab(n, s, sp, why, len);
	if (rc)
		return rc;
	if (slab_crcs(sp, sc)) {
		snprintf(why, len, "%.150s: cannot read it back", sp);
		return ALIGN_EIO;
	}
	if ((rc = write_state(n, vp, l, info, id, sc, why, len)) != 0)
		return rc;
	if (sync_dir(n)) {
		snprintf(why, len, "%.150s: cannot sync the directory: %s", n->dir,
		         strerror(errno));
		return ALIGN_EIO;
	}
	return 0;
}

static int commit(void *ctx, char *why, size_t len)
{
	store *n = ctx;
	char sp[1100], vp[1100], snew[1100], vnew[1100];
	paths(n, 0, sp, vp);
	paths(n, 1, snew, vnew);
	/* The slab first: until the state file follows, a restart sees the
	 * prepared state file alone and finishes the commit (load). */
	if (rename(snew, sp) != 0 || rename(vnew, vp) != 0 || sync_dir(n)) {
		snprintf(why, len, "%.150s: %s", n->dir, strerror(errno));
		return ALIGN_EIO;
	}
	return 0;
}

/* The prepared files, then their temporary names: names[from ..] removed. */
static void remove_prepared(store *n, int from)
{
	static const char *const names[] = {"alignd.slab.new", "alignd.volume.new",
	                                    "alignd.slab.new.tmp", "alignd.volume.new.tmp"};
	char p[1100];
	for (int i = from; i < 4; i++) {
		path(n, names[i], p, sizeof p);
		if (remove(p) != 0 && errno != ENOENT)
			log_warn("cannot remove %s", p);
	}
}

static void discard(void *ctx)
{
	store *n = ctx;
	fill_stop(n);
	remove_prepared(n, 0);
}

/* The state file into d, info and id; 0, or a code with the reason in why. */
static int read_state(store *n, const char *vp, align_layout_desc *d, align_volume *info,
                      uint64_t *id, uint32_t slab[2], char *why, size_t len)
{
	unsigned char h[STATE + 1];
	if (access(vp, F_OK) != 0 && errno == ENOENT) {
		snprintf(why, len, "%.150s: %s", vp, strerror(ENOENT));
		return 1; /* nothing was saved */
	}
	/* A FIFO or a device in its place is refused, never waited on. */
	int rc;
	align_error e = {0, ""};
	FILE *f = align__fopen_regular(vp, "state file", &rc, &e);
	if (!f) {
		snprintf(why, len, "%s", e.msg);
		return rc;
	}
	size_t got = fread(h, 1, sizeof h, f);
	fclose(f);
	if (got < 8 || memcmp(h, magic, 8)) {
		snprintf(why, len, "%.150s: not a volume state file", vp);
		return ALIGN_EFORMAT;
	}
	if (got != STATE) {
		snprintf(why, len, "%.150s: %zu bytes, want %d", vp, got, STATE);
		return got < STATE ? ALIGN_ETRUNCATED : ALIGN_EFORMAT;
	}
	if (be32_get(h + 92) != crc(h, 92)) {
		snprintf(why, len, "%.150s: checksum mismatch (corrupt)", vp);
		return ALIGN_ECHECKSUM;
	}
	*id = be64_get(h + 24);
	if (be32_get(h + 8) != n->q || be32_get(h + 12) != n->p || be32_get(h + 16) != n->ring_id) {
		int same = be32_get(h + 12) == n->p && be32_get(h + 16) == n->ring_id;
		snprintf(why, len, "%.150s: saved by node %u of %s ring of %u nodes", vp,
		         be32_get(h + 8), same ? "this" : "another", be32_get(h + 12));
		return ALIGN_EMISMATCH;
	}
	d->nx = be32_get(h + 32);
	d->ny = be32_get(h + 36);
	d->nz = be32_get(h + 40);
	d->voxel_bytes = be32_get(h + 44);
	d->nodes = n->p;
	d->partition = (int)be32_get(h + 52);
	d->pad = be32_get(h + 56);
	double sp3[3];
	for (int i = 0; i < 3; i++) {
		uint64_t v = be64_get(h + 64 + 8 * i);
		memcpy(&sp3[i], &v, sizeof v);
	}
	*info = (align_volume){.nx = d->nx, .ny = d->ny, .nz = d->nz,
	                         .type = (int)be32_get(h + 48),
	                         .sx = sp3[0], .sy = sp3[1], .sz = sp3[2]};
	slab[0] = be32_get(h + 20);
	slab[1] = be32_get(h + 88);
	return 0;
}

/* Is the prepared state file in vnew that of the slab file sp: 1 with *id. */
static int prepared_pair(store *n, const char *sp, const char *vnew, uint64_t *id)
{
	char why[ALIGN_WIRE_TEXT_MAX + 1];
	align_layout_desc d;
	align_volume info;
	uint32_t want[2], have[2];
	return read_state(n, vnew, &d, &info, id, want, why, sizeof why) == 0 &&
	       slab_crcs(sp, have) == 0 && have[0] == want[0] && have[1] == want[1];
}

/* A commit cut short between its renames (the slab is the new one, the
 * state file still the old) is finished.  A complete prepared pair is kept:
 * a failure may have cut the commit pass before it reached this node, and
 * the ring may yet show that the volume was committed (node_store's
 * pending).  Anything else prepared is dropped. */
static void recover(store *n)
{
	char sp[1100], vp[1100], snew[1100], vnew[1100];
	uint64_t id = 0;
	paths(n, 0, sp, vp);
	paths(n, 1, snew, vnew);
	if (access(snew, F_OK) != 0 && prepared_pair(n, sp, vnew, &id) && rename(vnew, vp) == 0) {
		sync_dir(n);
		log_info("finished the commit of volume %016llx", (unsigned long long)id);
	}
	if (!prepared_pair(n, snew, vnew, &id))
		discard(n);
	else if (!n->file) /* what a crash cut short of another submit */
		remove_prepared(n, 2);
}

static int pending(void *ctx, uint64_t *id)
{
	store *n = ctx;
	char snew[1100], vnew[1100];
	paths(n, 1, snew, vnew);
	return prepared_pair(n, snew, vnew, id);
}

static int load(void *ctx, align_layout **lp, align_slab **sp_out, align_volume *info,
                uint64_t *id, char *why, size_t len)
{
	store *n = ctx;
	char sp[1100], vp[1100];
	align_layout_desc d;
	align_layout *l = NULL;
	align_slab *s = NULL;
	align_error e = {0, ""};
	paths(n, 0, sp, vp);
	uint32_t want[2], have[2];
	recover(n);
	int rc = read_state(n, vp, &d, info, id, want, why, len);
	if (rc == 1) /* never saved, or forgotten for a new submit */
		return 1;
	if (rc == 0 && slab_crcs(sp, have) == 0 && (have[0] != want[0] || have[1] != want[1])) {
		snprintf(why, len, "slab file %.150s: not the slab of volume %016llx "
		         "(another volume's?)", sp, (unsigned long long)*id);
		rc = ALIGN_EMISMATCH;
	}
	if (rc == 0 && (rc = align_layout_create(&l, &d)) != 0)
		snprintf(why, len, "%.150s: geometry %zux%zux%zu: %s", vp, d.nx, d.ny, d.nz,
		         align_strerror(rc));
	if (rc == 0 && (rc = align_slab_create(&s, l, n->q)) != 0)
		snprintf(why, len, "%.150s: %s", sp, align_strerror(rc));
	if (rc == 0 && (rc = align_slab_restore(s, sp, &e)) != 0)
		snprintf(why, len, "%.250s", e.msg); /* names the slab file */
	if (rc) {
		align_slab_destroy(s);
		align_layout_destroy(l);
		return rc;
	}
	*lp = l;
	*sp_out = s;
	return 0;
}

int store_init(store *s, node_store *ns, const char *dir, unsigned q, unsigned p,
               uint32_t ring_id)
{
	if (!dir[0]) /* data-dir none: nothing is kept */
		return 0;
	*s = (store){.q = q};
	snprintf(s->dir, sizeof s->dir, "%s", dir);
	s->p = p;
	s->ring_id = ring_id;
	*ns = (node_store){s, s->dir, prepare, fill, commit, discard, load, pending};
	return 1;
}
