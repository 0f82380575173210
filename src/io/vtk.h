/* vtk.h - what the legacy VTK module (vtk.c) and the XML VTU module (vtu.c)
 * share: the cell list a graft mesh is written as, node-order permutations
 * between UGRID and VTK, a typed value sink for ASCII or binary output, VTK
 * scalar types, and the builder that turns VTK cells back into a mesh.
 *
 * Cells written, in this order: the volume elements in global id order
 * (tets, pyramids, prisms, hexahedra), then the boundary triangles, then the
 * boundary quads.  Per-cell data: "zone" (face zone tag, 0 for volume cells),
 * "kind" (the VTK cell type), "quality" (gr_elem_quality, 0 for faces). */
#ifndef GR_IO_VTK_H
#define GR_IO_VTK_H

#include <stddef.h>
#include <stdint.h>
#include "graft.h"
#include "io/ioutil.h"

/* VTK linear cell types (vtkCellType.h numbering, stable since VTK 4). */
enum {
    GR_VTK_VERTEX = 1, GR_VTK_POLY_VERTEX = 2, GR_VTK_LINE = 3, GR_VTK_POLY_LINE = 4,
    GR_VTK_TRIANGLE = 5, GR_VTK_TRIANGLE_STRIP = 6, GR_VTK_POLYGON = 7, GR_VTK_PIXEL = 8,
    GR_VTK_QUAD = 9, GR_VTK_TETRA = 10, GR_VTK_VOXEL = 11, GR_VTK_HEXAHEDRON = 12,
    GR_VTK_WEDGE = 13, GR_VTK_PYRAMID = 14
};

/* ---- writing ---- */

/* Number of cells written for m (volume elements + boundary faces). */
int64_t gr_vtk_ncell(const gr_mesh *m);
/* Cell c (0 <= c < gr_vtk_ncell): nodes in VTK order into nodes[8], its VTK
 * type, zone tag (0 for volume cells) and, for volume cells, the graft kind
 * and a pointer to its UGRID-order nodes (*ugrid = NULL for faces).
 * Returns the node count. */
int gr_vtk_cell(const gr_mesh *m, int64_t c, int32_t nodes[8], int *type, int32_t *zone,
                int *kind, const int32_t **ugrid);
/* Quality written for cell c (finite; 0 for boundary faces). */
double gr_vtk_cell_quality(const gr_mesh *m, int64_t c);
/* Check the mesh (gr_mesh_validate: indices in range, finite coordinates)
 * and the user fields of o: names, component counts, data; in ASCII all
 * field values must be finite (VTK's text readers reject nan/inf). */
int gr_vtk_check_fields(gr_ctx *ctx, const gr_mesh *m, const gr_write_opts *o, int ascii);
/* A field name as one token without blanks or markup (for the legacy
 * format); i is used for an empty name. */
void gr_vtk_field_name(char *out, size_t n, const char *name, int32_t i);

enum { GR_VTK_SINK_ASCII = 0, GR_VTK_SINK_BE = 1, GR_VTK_SINK_LE = 2 };

/* Buffered typed output: ASCII text (doubles in shortest round-trip form,
 * blank separated, a newline at gr_vtk_put_eol or every 12 values) or raw
 * binary in either byte order. */
typedef struct gr_vtk_sink {
    gr_wfile *w;
    int mode;
    int col;          /* values on the current ASCII line */
    size_t n;
    unsigned char buf[8192];
} gr_vtk_sink;

void gr_vtk_sink_init(gr_vtk_sink *s, gr_wfile *w, int mode);
void gr_vtk_put_f64(gr_vtk_sink *s, double x);
void gr_vtk_put_i64(gr_vtk_sink *s, int64_t x);
void gr_vtk_put_i32(gr_vtk_sink *s, int32_t x);
void gr_vtk_put_u8(gr_vtk_sink *s, unsigned x);
void gr_vtk_put_eol(gr_vtk_sink *s);
/* Flush the buffer (ASCII: ends an unfinished line). */
void gr_vtk_sink_flush(gr_vtk_sink *s);

/* ---- scalar types in files ---- */

enum {
    GR_VTK_T_NONE = 0, GR_VTK_T_I8, GR_VTK_T_U8, GR_VTK_T_I16, GR_VTK_T_U16, GR_VTK_T_I32,
    GR_VTK_T_U32, GR_VTK_T_I64, GR_VTK_T_U64, GR_VTK_T_F32, GR_VTK_T_F64
};

/* Legacy type names ("int", "unsigned_char", "vtktypeint64", ...), any case. */
int gr_vtk_type_legacy(const char *s);
/* XML type names ("Int32", "Float64", ...), len bytes. */
int gr_vtk_type_xml(const char *s, size_t len);
int gr_vtk_type_size(int t);
int gr_vtk_type_is_float(int t);
/* Decode one binary value of type t at p (big: 1 = big-endian). */
double gr_vtk_raw_f64(const unsigned char *p, int t, int big);
/* As an integer; 0 and *v when the value is integral and |v| < 2^62. */
int gr_vtk_raw_i64(const unsigned char *p, int t, int big, int64_t *v);
/* Text value as an integer (integral floats accepted); 0 on success. */
int gr_vtk_text_i64(const char *tok, int64_t *v);

/* ---- reading ---- */

/* Cells as read: cell c has VTK type type[c] and nodes
 * conn[off[c] .. off[c+1]-1] (0-based); zone[c] tags faces (NULL: tag 1). */
typedef struct gr_vtk_cells {
    int64_t ncell;
    const int32_t *type;
    const int64_t *off;   /* ncell + 1 */
    const int64_t *conn;
    const int32_t *zone;
} gr_vtk_cells;

/* Fill out's faces and elements from the cells (out->nnode, out->xyz set).
 * Triangles, quads, pixels, strips and 3- or 4-sided polygons become faces;
 * tetra, pyramid, wedge, hexahedron and voxel become elements (reordered to
 * UGRID); vertices and lines are ignored; other types are unsupported. */
int gr_vtk_build_mesh(gr_ctx *ctx, const char *name, const gr_vtk_cells *cells, gr_mesh *out);

#endif
