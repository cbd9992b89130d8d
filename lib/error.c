/* Error codes and their text (align.h, "Errors"). */
#include <stdio.h>
#include <string.h>
#include "internal.h"

static const struct {
	int code;
	const char *name;
	const char *text;
} errors[] = {
	{ALIGN_OK, "ALIGN_OK", "success"},
	{ALIGN_EINVAL, "ALIGN_EINVAL", "invalid argument"},
	{ALIGN_ENOMEM, "ALIGN_ENOMEM", "out of memory"},
	{ALIGN_EANGLE, "ALIGN_EANGLE", "angle is not a finite number"},
	{ALIGN_EDIMS, "ALIGN_EDIMS", "volume dimensions out of range"},
	{ALIGN_EOVERFLOW, "ALIGN_EOVERFLOW", "size overflows the address space"},
	{ALIGN_ENODES, "ALIGN_ENODES", "node count out of range"},
	{ALIGN_EMISMATCH, "ALIGN_EMISMATCH", "objects of different geometry"},
	{ALIGN_ESTATE, "ALIGN_ESTATE", "object is not in the state the operation needs"},
	{ALIGN_EIO, "ALIGN_EIO", "input/output error"},
	{ALIGN_EFORMAT, "ALIGN_EFORMAT", "malformed input"},
	{ALIGN_EUNSUPPORTED, "ALIGN_EUNSUPPORTED", "unsupported feature"},
	{ALIGN_ETRUNCATED, "ALIGN_ETRUNCATED", "input is truncated"},
	{ALIGN_ECHECKSUM, "ALIGN_ECHECKSUM", "checksum mismatch"},
	{ALIGN_EPROTO, "ALIGN_EPROTO", "protocol error"},
	{ALIGN_ERANGE, "ALIGN_ERANGE", "value out of range"},
	{ALIGN_ELIMIT, "ALIGN_ELIMIT", "configured limit exceeded"},
	{ALIGN_ETIMEDOUT, "ALIGN_ETIMEDOUT", "timed out"},
	{ALIGN_ECONN, "ALIGN_ECONN", "connection failed or lost"},
	{ALIGN_EAUTH, "ALIGN_EAUTH", "authentication failed"},
};

/* One entry per code, ALIGN_OK to ALIGN_ELAST, in order. */
_Static_assert(sizeof errors / sizeof errors[0] == 1 - ALIGN_ELAST,
               "every code from ALIGN_OK to ALIGN_ELAST has its entry");

static int find(int code)
{
	for (size_t i = 0; i < sizeof errors / sizeof errors[0]; i++)
		if (errors[i].code == code)
			return (int)i;
	return -1;
}

const char *align_strerror(int code)
{
	int i = find(code);
	return i < 0 ? "unknown error" : errors[i].text;
}

const char *align_err_name(int code)
{
	int i = find(code);
	return i < 0 ? "ALIGN_E?" : errors[i].name;
}

const char *align_version(void)
{
	return ALIGN_VERSION_STRING;
}

const char *align__syserr(int e, char *buf, size_t n)
{
	/* The XSI strerror_r (no _GNU_SOURCE), unlike strerror(), is
	 * thread-safe. */
	if (strerror_r(e, buf, n) != 0)
		snprintf(buf, n, "error %d", e);
	return buf;
}
