/* Logging (log.h).  One line per message, never more than one syscall. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <syslog.h>
#include <time.h>
#include <unistd.h>
#include "log.h"

static struct {
	int foreground, level, syslog_open, journal, detached;
	char *path;
	FILE *file;
} lg = {1, LOG_LEVEL_INFO, 0, -1, 0, NULL, NULL};

/* Is standard error the journal?  systemd says so in $JOURNAL_STREAM,
 * "device:inode" of the stream it connected (systemd.exec(5)). */
static int stderr_is_journal(void)
{
	const char *js = getenv("JOURNAL_STREAM");
	unsigned long long dev, ino;
	struct stat st;
	return js && sscanf(js, "%llu:%llu", &dev, &ino) == 2 && fstat(STDERR_FILENO, &st) == 0 &&
	       (unsigned long long)st.st_dev == dev && (unsigned long long)st.st_ino == ino;
}

int log_init(int foreground, int level, const char *file)
{
	lg.foreground = foreground;
	lg.level = level;
	free(lg.path);
	lg.path = file && *file ? strdup(file) : NULL;
	if (lg.path && !foreground)
		return log_reopen();
	if (!foreground) {
		openlog("alignd", LOG_PID | LOG_NDELAY, LOG_DAEMON);
		lg.syslog_open = 1;
	}
	return 0;
}

void log_detached(void)
{
	lg.detached = 1;
}

int log_reopen(void)
{
	if (!lg.path || lg.foreground)
		return 0;
	FILE *f = fopen(lg.path, "a");
	if (!f)
		return -1;
	setvbuf(f, NULL, _IOLBF, 0);
	if (lg.file)
		fclose(lg.file);
	lg.file = f;
	return 0;
}

static void vlog(int pri, const char *fmt, va_list ap, const char *err)
{
	char line[1024];
	int n = vsnprintf(line, sizeof line, fmt, ap);
	if (n < 0)
		return;
	if (err)
		snprintf(line + strlen(line), sizeof line - strlen(line), ": %s", err);
	/* Until a detaching daemon is ready, its warnings reach the terminal too. */
	if (!lg.foreground && !lg.detached && pri <= LOG_WARNING)
		fprintf(stderr, "alignd: %s\n", line);
	if (lg.file || lg.foreground || !lg.syslog_open) {
		FILE *out = lg.file ? lg.file : stderr;
		char stamp[32] = "";
		time_t t = time(NULL);
		struct tm tm;
		if (lg.journal < 0)
			lg.journal = stderr_is_journal();
		if (lg.file && localtime_r(&t, &tm))
			strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M:%S ", &tm);
		else if (!lg.file && lg.journal) /* the journal stamps lines and reads "<N>" */
			snprintf(stamp, sizeof stamp, "<%d>", pri);
		fprintf(out, "%salignd: %s\n", stamp, line);
		fflush(out);
	} else {
		syslog(pri, "%s", line);
	}
}

#define LOGFN(name, pri, lvl, witherr)                       \
	void name(const char *fmt, ...)                      \
	{                                                    \
		int saved = errno;                           \
		if (lg.level < (lvl))                        \
			return;                              \
		va_list ap;                                  \
		va_start(ap, fmt);                           \
		vlog(pri, fmt, ap, witherr ? strerror(saved) : NULL); \
		va_end(ap);                                  \
		errno = saved;                               \
	}

LOGFN(log_warn, LOG_WARNING, LOG_LEVEL_WARN, 1)
LOGFN(log_warnx, LOG_WARNING, LOG_LEVEL_WARN, 0)
LOGFN(log_info, LOG_INFO, LOG_LEVEL_INFO, 0)
LOGFN(log_debug, LOG_DEBUG, LOG_LEVEL_DEBUG, 0)

void fatal(const char *fmt, ...)
{
	int saved = errno;
	va_list ap;
	va_start(ap, fmt);
	vlog(LOG_CRIT, fmt, ap, strerror(saved));
	va_end(ap);
	exit(1);
}

void fatalx(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vlog(LOG_CRIT, fmt, ap, NULL);
	va_end(ap);
	exit(1);
}
