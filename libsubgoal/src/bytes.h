/* Little-endian reads from unaligned bytes (tables may sit anywhere, even in ROM). Written as
 * byte assembly so they are correct on any host; compilers turn them into single loads. */
#ifndef SG_BYTES_H
#define SG_BYTES_H

#include <stdint.h>
#include <string.h>

static inline uint32_t sg_rd_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static inline uint16_t sg_rd_u16(const unsigned char *p)
{
    return (uint16_t)((unsigned)p[0] | ((unsigned)p[1] << 8));
}

static inline int32_t sg_rd_i32(const unsigned char *p)
{
    uint32_t u = sg_rd_u32(p);
    int32_t v;
    memcpy(&v, &u, sizeof v);
    return v;
}

static inline double sg_rd_f64(const unsigned char *p)
{
    uint64_t u = (uint64_t)sg_rd_u32(p) | ((uint64_t)sg_rd_u32(p + 4) << 32);
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

#endif
