/*
 * alignd's logging, after OpenBSD's log.c: warn (with errno), warnx, info,
 * debug, fatal.  To stderr in the foreground -- with the "<N>" priority
 * prefixes of sd-daemon(3) when stderr is the journal; otherwise to a log
 * file when one is configured, else to syslog (facility daemon).
 */
#ifndef ALIGND_LOG_H
#define ALIGND_LOG_H

#if defined(__GNUC__)
#define LOG_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define LOG_PRINTF(a, b)
#endif

enum { LOG_LEVEL_WARN = 0, LOG_LEVEL_INFO = 1, LOG_LEVEL_DEBUG = 2 };

/* file may be NULL.  Until log_init() runs, messages go to stderr.  -1
 * (errno set) if the log file cannot be opened. */
int log_init(int foreground, int level, const char *file);
/* Standard error is gone: a detached daemon logs only where log_init said. */
void log_detached(void);
/* Reopen the log file (SIGHUP), so that rotation works; 0 or -1. */
int log_reopen(void);
void log_warn(const char *fmt, ...) LOG_PRINTF(1, 2);
void log_warnx(const char *fmt, ...) LOG_PRINTF(1, 2);
void log_info(const char *fmt, ...) LOG_PRINTF(1, 2);
void log_debug(const char *fmt, ...) LOG_PRINTF(1, 2);
_Noreturn void fatal(const char *fmt, ...) LOG_PRINTF(1, 2);
_Noreturn void fatalx(const char *fmt, ...) LOG_PRINTF(1, 2);

#endif
