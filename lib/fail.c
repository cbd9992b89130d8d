/*
 * align__fail (internal.h), in a file of its own: libalign_mpi.so carries
 * a copy of it (and of parse.c, whose C-locale printing it uses) for the
 * wire codec, which libalign.so does not export.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

void align__vfit(char *msg, size_t cap, const char *fmt, va_list ap)
{
	char buf[1024] = "", *all = buf;
	va_list again;
	va_copy(again, ap);
	int n = align__vsnprintf(buf, sizeof buf, fmt, ap);
	/* Longer than buf (paths, twice): the whole of it, so that its end
	 * is the reason; without memory, buf's start and the cut. */
	if (n >= (int)sizeof buf && (all = malloc((size_t)n + 1)) != NULL)
		n = align__vsnprintf(all, (size_t)n + 1, fmt, again);
	va_end(again);
	if (!all)
		all = buf;
	size_t len = n < 0 ? 0 : all == buf && (size_t)n >= sizeof buf ? sizeof buf - 1 : (size_t)n;
	if (cap == 0 || len < cap) {
		if (cap)
			memcpy(msg, all, len + 1);
		if (all != buf)
			free(all);
		return;
	}
	/* Too long (a deep path, say): its start and its end, where the
	 * reason is, around "...", cut between UTF-8 characters. */
	size_t head = (cap - 4) / 3, tail = cap - 4 - head;
	while (head > 0 && (all[head] & 0xc0) == 0x80)
		head--;
	size_t from = len - tail;
	while (from < len && (all[from] & 0xc0) == 0x80)
		from++;
	memcpy(msg, all, head);
	memcpy(msg + head, "...", 3);
	memcpy(msg + head + 3, all + from, len - from + 1);
	if (all != buf)
		free(all);
}

int align__fail(align_error *err, int code, const char *fmt, ...)
{
	if (err) {
		va_list ap;
		err->code = code;
		va_start(ap, fmt);
		align__vfit(err->msg, sizeof err->msg, fmt, ap);
		va_end(ap);
	}
	return code;
}
