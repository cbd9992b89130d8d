/* Stopping on a signal once the frames in flight are written (stop.h). */
#include <signal.h>
#include <string.h>
#include "stop.h"

static volatile sig_atomic_t caught;

static void on_signal(int sig)
{
	caught = sig;
}

static void mask(int how)
{
	sigset_t s;
	sigemptyset(&s);
	sigaddset(&s, SIGINT);
	sigaddset(&s, SIGTERM);
	sigaddset(&s, SIGHUP);
	sigprocmask(how, &s, NULL);
}

void stop_init(void)
{
	static const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
	struct sigaction sa;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal; /* no SA_RESTART: the wait returns EINTR */
	sigemptyset(&sa.sa_mask);
	for (int i = 0; i < 3; i++)
		sigaction(sigs[i], &sa, NULL);
	mask(SIG_BLOCK);
}

int stop_wait_begin(void)
{
	mask(SIG_UNBLOCK);
	return caught;
}

void stop_wait_end(void)
{
	mask(SIG_BLOCK);
}

int stop_signal(void)
{
	return caught;
}

void stop_exit(void)
{
	int sig = caught;
	if (!sig)
		return;
	signal(sig, SIG_DFL);
	mask(SIG_UNBLOCK);
	raise(sig);
}
