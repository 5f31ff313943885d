; A ray's final value to the frame buffer unit over the central bus: RayTracingProcessor::
; final_value with machine::encode_final (models/machine/ray_message.hpp) as TMS320C40 code. Its
; five words are word 0 the pixel address, 1-4 r, g, b, a; the segment's slot holds them as
; message.asm's layout does (the colour as it was composited, the pixel as it came). Reached after
; message.asm's "leaves" path (which computes the next point, finds it outside and writes
; nothing) and for a terminated ray's end of segment. The bus's time for the words is the central
; bus's (the machine's), so they are written here as stores with no wait state.
;
; In:  AR0 -> the segment: +6..+9 r, g, b, a, +10 the pixel (message.asm's layout)
;      AR2 -> the bus interface's final-value words (5)
; Out: the five words written. Uses R0; AR0 advanced by 10, AR2 by 4.
; Paths: one.

        .text
        .global final
final:
        ldi     *+ar0(10),r0            ; w[0] = m.pixel
        sti     r0,*ar2++(1)
        nop     *++ar0(6)               ; AR0 -> r
        ldi     *ar0++(1),r0            ; w[1..4] = r, g, b, a as they are (float_bits): copied, one a cycle
        rpts    2
        ldi     *ar0++(1),r0 || sti r0,*ar2++(1)
        sti     r0,*ar2                 ; w[4] = a
        retsu
