/*
 * Stopping on SIGINT, SIGTERM and SIGHUP without losing a frame.  Outside
 * a frame loop the signals end alignctl at once, as by default.  Inside
 * one (stop_graceful(1)) they only set a flag and interrupt the main
 * thread's wait for input; the command then stops taking frames, lets the
 * frames in flight be written (no temporary file is left behind) and ends
 * as the signal would have ended it (stop_exit()).  The frame writer
 * thread blocks them, so that they reach the thread that waits.
 */
#ifndef ALIGNCTL_STOP_H
#define ALIGNCTL_STOP_H

/* Install the handlers (no SA_RESTART: a wait returns EINTR). */
void stop_init(void);
/* 1: a signal sets the flag; 0: it ends the program at once. */
void stop_graceful(int on);
/* The signal caught, or 0. */
int stop_signal(void);
/* If a signal was caught: its default action, now. */
void stop_exit(void);
/* fn (async-signal-safe: kill, waitpid, ...) runs in the handler as soon
 * as a signal is caught, graceful or not; NULL: none.  alignctl demo kills
 * its nodes with it, so that no wait on them outlasts the signal. */
void stop_hook(void (*fn)(void));

#endif
