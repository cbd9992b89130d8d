/*
 * libalign frames: RGBA images and OpenEXR files.
 * Part of <align.h>; include that, not this file.
 */
#ifndef ALIGN_FRAME_H
#define ALIGN_FRAME_H

#endif
