/* Child processes that never outlive alignctl (proc.c). */
#ifndef ALIGNCTL_PROC_H
#define ALIGNCTL_PROC_H

#include <stddef.h>
#include <sys/types.h>

/* Seconds on the monotonic clock. */
double proc_now(void);
/* This thread's CPU time in seconds: what a single-threaded piece of work
 * took, whatever else the machine ran. */
double proc_thread_cpu(void);
/* Start argv with stdout/stderr to files (NULL: /dev/null), stdin from
 * /dev/null; the child dies with us.  Returns the pid or -1. */
pid_t proc_spawn(char *const argv[], const char *out, const char *err);
/* fork() with the same guarantees; 0 in the child. */
pid_t proc_fork(void);
/* Reap pid within timeout_s (< 0: no limit; past it the child is killed):
 * its exit code, or -1. */
int proc_wait(pid_t pid, double timeout_s);
/* Run to completion within timeout_s; exit code, or -1 if it could not
 * run, was killed or timed out. */
int proc_run(char *const argv[], const char *out, const char *err, double timeout_s);
/* SIGTERM, up to 1 s, then SIGKILL; reaps it. */
void proc_kill(pid_t pid);
/* Kill every child still registered: for atexit() and signal handlers
 * (only kill() and waitpid(), both async-signal-safe). */
void proc_kill_all(void);
/* Resident memory of pid in bytes (VmRSS), or 0. */
size_t proc_rss(pid_t pid);

#endif
