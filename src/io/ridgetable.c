/* ridgetable.c - the ridge table (the paper's input D): one ridge per line,
 *     zoneA zoneB [x1|y2|z3...] nodes
 * '#' starts a comment; zone 0 is the surrounding baseline wall. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "io/ioutil.h"

static int rt_parse_line(gr_lex *lx, gr_ridge_rule *r)
{
    char tok[4][64];
    int n = 0, i;
    int64_t v;
    while (!gr_lex_at_eol(lx) && *lx->p != '#') {
        if (n == 4)
            return gr_lex_error(lx, GR_EFORMAT, "too many fields (expected: zoneA zoneB "
                                "[x1|y2|z3] nodes)", NULL);
        GR_TRY(gr_lex_token(lx, tok[n], sizeof tok[n], "ridge table field"));
        if (tok[n][0] == '#') {
            gr_lex_next_line(lx);
            lx->line--;
            break;
        }
        n++;
    }
    if (n != 3 && n != 4)
        return gr_lex_error(lx, GR_EFORMAT, "expected: zoneA zoneB [x1|y2|z3] nodes", NULL);
    memset(r, 0, sizeof *r);
    for (i = 0; i < n; i++) {
        char *e;
        long x;
        if (i == 2 && n == 4) {
            if ((tok[i][0] != 'x' && tok[i][0] != 'y' && tok[i][0] != 'z') || !tok[i][1])
                return gr_lex_error(lx, GR_EFORMAT, "qualifier must be x, y or z followed by "
                                    "an order, got", tok[i]);
            x = strtol(tok[i] + 1, &e, 10);
            if (*e || x < 1 || x > 2147483647L)
                return gr_lex_error(lx, GR_EFORMAT, "bad qualifier order in", tok[i]);
            r->axis = tok[i][0];
            r->order = (int32_t)x;
            continue;
        }
        x = strtol(tok[i], &e, 10);
        if (*e || x < 0 || x > 2147483647L)
            return gr_lex_error(lx, GR_EFORMAT, "expected a non-negative integer, got", tok[i]);
        v = x;
        if (i == 0)
            r->zone_a = (int32_t)v;
        else if (i == 1)
            r->zone_b = (int32_t)v;
        else
            r->nodes = (int32_t)v;
    }
    if (r->nodes < 2)
        return gr_lex_error(lx, GR_EFORMAT, "a ridge needs at least 2 nodes", NULL);
    return GR_OK;
}

int gr_ridge_table_parse(gr_ctx *ctx, const char *buf, size_t len, const char *name,
                         gr_ridge_rule **rules, int32_t *n)
{
    gr_lex lx;
    gr_ridge_rule *out = NULL;
    int32_t count = 0, cap = 0;
    int rc = GR_OK;
    *rules = NULL;
    *n = 0;
    gr_lex_init(&lx, ctx, name, buf, len);
    while (rc == GR_OK && lx.p < lx.end) {
        if (gr_lex_at_eol(&lx) || *lx.p == '#') {
            gr_lex_next_line(&lx);
            continue;
        }
        if (count == cap) {
            cap = cap ? 2 * cap : 16;
            if ((rc = gr_realloc(ctx, (void **)&out, (size_t)cap, sizeof *out)) != GR_OK)
                break;
        }
        rc = rt_parse_line(&lx, &out[count]);
        if (rc == GR_OK) {
            count++;
            gr_lex_next_line(&lx);
        }
    }
    if (rc != GR_OK) {
        gr_free(ctx, out);
        return rc;
    }
    *rules = out;
    *n = count;
    return GR_OK;
}

int gr_ridge_table_read(gr_ctx *ctx, const char *path, gr_ridge_rule **rules, int32_t *n)
{
    char *buf;
    size_t len;
    int rc;
    GR_TRY(gr_file_read_all(ctx, path, &buf, &len));
    rc = gr_ridge_table_parse(ctx, buf, len, path, rules, n);
    gr_free(ctx, buf);
    return rc;
}
