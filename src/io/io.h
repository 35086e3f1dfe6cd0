/* kartopt io: readers of frame, maneuver and problem files, writers of CSV,
 * JSON, VTK and plots.  Converts file units (mm, deg, bar) to SI at parse
 * time; does no physics.  Every reader reports bad input through ko_ctx with
 * the file, line, column and key at fault. */
#ifndef KO_IO_H
#define KO_IO_H

#include "core/core.h"
#include "fem/fem.h"

/* Reads a frame file (YAML, following `extend`) and meshes it into *out.
 * The caller owns *out (ko_frame_destroy).  KO_ERR_INPUT on bad input. */
ko_status ko_io_read_frame(const char *path, ko_frame **out, ko_ctx *ctx);

#endif
