/* Views as they arrive, and the pace of an interactive stream (views.h). */
#include <errno.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"
#include "views.h"

const char *const level_names[] = {"full", "preview"};

double views_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int push_line(views *l, const char *text, size_t len)
{
	l->lineno++;
	align_view_angles a;
	align_error err = {0, ""};
	int k = align_angles_parse_buf(text, len, &a, &err);
	if (k < 0) {
		cli_error("%s:%lu: %s", l->name, l->lineno, err.msg);
		l->bad = 1;
		return 0;
	}
	if (k == 0)
		return 0;
	if (l->qn == l->qcap) {
		size_t ncap = l->qcap ? 2 * l->qcap : 64;
		view *nq = realloc(l->q, ncap * sizeof *nq);
		if (!nq)
			return cli_error("out of memory"), -1;
		l->q = nq;
		l->qcap = ncap;
	}
	l->q[l->qn++] = (view){a, l->index++, l->lineno};
	l->last = views_now();
	return 0;
}

int views_read(views *l)
{
	ssize_t got = read(l->fd, l->buf + l->len, sizeof l->buf - 1 - l->len);
	if (got < 0 && (errno == EINTR || errno == EAGAIN))
		return 0;
	if (got < 0)
		return cli_error("%s: %s", l->name, strerror(errno)), -1;
	if (got == 0) {
		l->eof = 1;
		if (l->len && !l->skip) { /* a last line without its newline */
			size_t n = l->len;
			l->len = 0;
			return push_line(l, l->buf, n);
		}
		return 0;
	}
	l->len += (size_t)got;
	char *start = l->buf, *nl;
	while ((nl = memchr(start, '\n', l->len - (size_t)(start - l->buf))) != NULL) {
		if (l->skip)
			l->skip = 0, l->lineno++;
		else if (push_line(l, start, (size_t)(nl - start)))
			return -1;
		start = nl + 1;
	}
	l->len -= (size_t)(start - l->buf);
	memmove(l->buf, start, l->len);
	if (l->len == sizeof l->buf - 1) { /* no line is this long */
		cli_error("%s:%lu: line too long", l->name, l->lineno + 1);
		l->bad = l->skip = 1;
		l->len = 0;
	}
	return 0;
}

int views_drain(views *l)
{
	while (!l->eof) {
		struct pollfd pf = {l->fd, POLLIN, 0};
		int w = poll(&pf, 1, 0);
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0 || !(pf.revents & (POLLIN | POLLHUP | POLLERR)))
			return 0;
		if (views_read(l))
			return -1;
	}
	return 0;
}

int pacer_next(pacer *p, views *l, double now, view *v, int *level, double *wait)
{
	*wait = -1;
	if (l->qn) {
		size_t k = p->latest || p->interactive ? l->qn - 1 : 0;
		*v = l->q[k];
		memmove(l->q, l->q + k + 1, (l->qn - k - 1) * sizeof *l->q);
		l->qn -= k + 1;
		p->dropped += k;
		/* The last view of an ended stream is the frame that stays. */
		*level = p->interactive && !(l->eof && !l->qn) &&
		         (k || now - l->last < p->pause) ? LEVEL_PREVIEW : LEVEL_FULL;
		p->owed = *level == LEVEL_PREVIEW;
		p->last = *v;
		return 1;
	}
	if (p->owed && (l->eof || now - l->last >= p->pause)) {
		*v = p->last;
		*level = LEVEL_FULL;
		p->owed = 0;
		return 1;
	}
	if (p->owed) {
		*wait = l->last + p->pause - now;
		return 0;
	}
	return l->eof ? -1 : 0;
}

void level_opts(int level, const align_render_opts *full, align_render_opts *o)
{
	*o = *full;
	if (level != LEVEL_PREVIEW)
		return;
	o->samples = 1;
	o->nlights = 0;
	memset(o->light, 0, sizeof o->light); /* unused lights travel as zeros */
	o->stride = 2;
}
