/*
 * Stopping on SIGINT, SIGTERM and SIGHUP without losing a frame: the
 * signals are blocked in every thread but where the main thread waits for
 * input (stop_wait_begin() .. stop_wait_end()), so they interrupt only that
 * wait; the command then stops taking frames, lets the frames in flight be
 * written (no temporary file is left behind) and ends as the signal would
 * have ended it (stop_exit()).
 */
#ifndef ALIGNCTL_STOP_H
#define ALIGNCTL_STOP_H

/* Install the handlers and block the signals in this thread and every
 * thread started after it.  Call once, before starting threads. */
void stop_init(void);
/* Let the signals in around a wait; the signal caught so far, or 0. */
int stop_wait_begin(void);
void stop_wait_end(void);
/* The signal caught, or 0. */
int stop_signal(void);
/* If a signal was caught: its default action, now. */
void stop_exit(void);

#endif
