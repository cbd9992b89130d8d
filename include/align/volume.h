/*
 * libalign volumes: in-memory volumes, NRRD and raw files, phantoms.
 * Part of <align.h>; include that, not this file.
 */
#ifndef ALIGN_VOLUME_H
#define ALIGN_VOLUME_H

#endif
