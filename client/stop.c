/* Stopping on a signal once the frames in flight are written (stop.h). */
#include <signal.h>
#include <string.h>
#include "stop.h"

static volatile sig_atomic_t caught, graceful;
static void (*volatile hook)(void);

void stop_hook(void (*fn)(void))
{
	hook = fn;
}

static void on_signal(int sig)
{
	if (hook)
		hook();
	if (!graceful) {
		signal(sig, SIG_DFL);
		raise(sig);
		return;
	}
	caught = sig;
}

void stop_init(void)
{
	static const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
	struct sigaction sa;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	for (int i = 0; i < 3; i++)
		sigaction(sigs[i], &sa, NULL);
}

void stop_graceful(int on)
{
	graceful = on;
	if (!on && caught)
		stop_exit();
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
	raise(sig);
}
