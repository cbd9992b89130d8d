/*
 * Child processes for alignctl's commands that run others (demo, bench):
 * every child is registered until reaped, dies with us (PR_SET_PDEATHSIG)
 * and is killed by proc_kill_all() on exit or a signal, so a failed or
 * interrupted run leaves no daemon behind.
 */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif
#include "proc.h"

#define MAXKIDS 32
static volatile pid_t kids[MAXKIDS];

double proc_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

double proc_thread_cpu(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void reg(pid_t p, pid_t old)
{
	for (int i = 0; i < MAXKIDS; i++)
		if (kids[i] == old) {
			kids[i] = p;
			return;
		}
}

void proc_kill_all(void)
{
	for (int i = 0; i < MAXKIDS; i++)
		if (kids[i] > 0)
			kill(kids[i], SIGKILL);
	for (int i = 0; i < MAXKIDS; i++)
		if (kids[i] > 0) {
			waitpid(kids[i], NULL, 0);
			kids[i] = 0;
		}
}

static void redirect(const char *path, int fd)
{
	int f = open(path ? path : "/dev/null", O_WRONLY | O_CREAT | O_TRUNC, 0644);
	if (f >= 0 && f != fd) {
		dup2(f, fd);
		close(f);
	}
}

pid_t proc_spawn(char *const argv[], const char *out, const char *err)
{
	pid_t p = proc_fork();
	if (p < 0)
		return -1;
	if (p == 0) {
		int in = open("/dev/null", O_RDONLY);
		if (in >= 0)
			dup2(in, STDIN_FILENO);
		redirect(out, STDOUT_FILENO);
		redirect(err, STDERR_FILENO);
		execv(argv[0], argv);
		_exit(127);
	}
	return p;
}

pid_t proc_fork(void)
{
	fflush(NULL);
	pid_t parent = getpid(), p = fork();
	if (p == 0) {
#ifdef __linux__
		prctl(PR_SET_PDEATHSIG, SIGKILL);
		if (getppid() != parent)
			_exit(127);
#endif
		(void)parent;
		for (int i = 0; i < MAXKIDS; i++)
			kids[i] = 0; /* the parent's children are not ours to kill */
		return 0;
	}
	if (p > 0)
		reg(p, 0);
	return p;
}

int proc_wait(pid_t pid, double timeout_s)
{
	double t0 = proc_now();
	int st;
	for (;;) {
		pid_t w = waitpid(pid, &st, WNOHANG);
		if (w == pid)
			break;
		if (w < 0 && errno != EINTR)
			return reg(0, pid), -1;
		if (timeout_s >= 0 && proc_now() - t0 > timeout_s) {
			kill(pid, SIGKILL);
			waitpid(pid, NULL, 0);
			reg(0, pid);
			return -1;
		}
		nanosleep(&(struct timespec){0, 2000000}, NULL);
	}
	reg(0, pid);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int proc_run(char *const argv[], const char *out, const char *err, double timeout_s)
{
	pid_t p = proc_spawn(argv, out, err);
	return p < 0 ? -1 : proc_wait(p, timeout_s);
}

void proc_kill(pid_t pid)
{
	if (pid <= 0)
		return;
	kill(pid, SIGTERM);
	proc_wait(pid, 1.0); /* SIGKILL after 1 s */
}

size_t proc_rss(pid_t pid)
{
	char path[64], line[256];
	snprintf(path, sizeof path, "/proc/%ld/status", (long)pid);
	FILE *f = fopen(path, "r");
	size_t kb = 0;
	if (!f)
		return 0;
	while (fgets(line, sizeof line, f))
		if (sscanf(line, "VmRSS: %zu kB", &kb) == 1)
			break;
	fclose(f);
	return kb * 1024;
}
