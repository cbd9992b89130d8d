/* Telling systemd how the service is doing (sd_notify(3), Type=notify). */
#ifndef ALIGND_NOTIFY_H
#define ALIGND_NOTIFY_H

/* Send state lines ("READY=1\nSTATUS=...") to $NOTIFY_SOCKET; nothing
 * without one.  0 or -1. */
int notify(const char *state);

#endif
