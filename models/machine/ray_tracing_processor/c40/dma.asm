; Taking a result record the DMA coprocessor copied (dsp.result_reading dma): the DMA set-up and the
; CPU's part of wait_record in models/machine/ray_tracing_processor/ray_tracing_processor.cpp, as
; TMS320C40 code. Channel 0 moves the record's six result registers of the voxel processor's port
; P1 (docs/register-map.md: RESULT_VALUE to RESULT_HIGHLIGHT, byte offsets 34h-48h, one word apart)
; into a record buffer in on-chip RAM, each read synchronised on the IIOF pin the result-valid line
; is wired to, then writes FLUSH; the CPU waits in IDLE for the channel's interrupt, decodes the
; record from the buffer as read_record.asm does from the port, and re-arms the channel.
;
; The channel runs a chain of two blocks by autoinitialisation (SPRU063 11.9): the block the link
; pointer names is loaded into the channel's registers before it runs. The record block (6 words,
; source P1's RESULT_VALUE, source index 1, destination the buffer, index 1; read-synchronised on
; the IIOF interrupt, autoinitialisation when its counter reaches 0) links to the flush block (1
; word from any memory word to P1's FLUSH; no synchronisation; terminated by the counter, which
; leaves START 10b, with the transfer-counter interrupt to the CPU), whose link pointer names the
; record block again. Why a chain: FLUSH is the channel's (one register file cannot move six words
; from one place and then one word to another), and the CPU re-arms the channel with one store of
; the control word (the transfer counter is 0, so it autoinitialises from the link pointer first:
; SPRU063 11.9, "method a"). Why re-arm per record at all: the buffer is free again only after the
; decode; a channel that ran on would overwrite it while it is read (a ring of buffers would not).
;
; The DMA's register layout is the brief's reading of SPRU063 chapter 11 and SPRS038's peripheral
; map (channel 0 from 0010 00A0h: control +0, source address +1, source index +2, transfer counter
; +3, destination address +4, destination index +5, link pointer +6, auxiliary count +7, auxiliary
; link pointer +8), not confirmed in the sources searched (docs/c40.md). The control words (their
; START 23:22, TRANSFER MODE 3:2, SPLIT MODE 14 fields were read; the synchronisation and TCC bits
; were not) are the frame's table's and the blocks' words, so no cycle depends on their values.
;
; dma_setup, once, before the first record:
; In:  AR2 -> channel 0's registers; AR3 -> the table: +0 the control word that starts the channel
;      with autoinitialisation first, +1 the record block's address
; Out: the link pointer set, the transfer counter 0, the channel started (it waits for the line).
; dma_record, per record (R0 = 1 when only end-of-segment records matter, else 0):
; In:  AR0 -> the buffer (+0 RESULT_VALUE, +1 RESULT_NORMAL_XY, +2 RESULT_NORMAL_Z_LENGTH,
;      +3 RESULT_COUNT_SEGMENT, +4 RESULT_LUT, +5 RESULT_HIGHLIGHT), AR1 -> the record
;      (read_record.asm's layout), AR2 and AR3 as for dma_setup
; Out: the record (a dropped one: value and flags only), the channel re-armed. Uses R1-R7.
; Paths: dropped, end of segment, point (read_record.asm's rule), each after one IDLE: the
; channel's interrupt is latched when the flush block ends, so IDLE returns at once if it came
; before (SPRU063 13, IDLE: it sets GIE and waits for an interrupt). dma_handler: its RETI.

        .text
        .global dma_setup
        .global dma_record
        .global dma_handler
dma_setup:
        ldi     *+ar3(1),r1
        sti     r1,*+ar2(6)             ; link pointer: the record block
        ldi     0,r1
        sti     r1,*+ar2(3)             ; transfer counter 0: autoinitialise before the first block
        ldi     *ar3,r1
        sti     r1,*ar2                 ; control: start
        retsu
dma_record:
        idle                            ; until the channel's interrupt: the record is in the buffer
        ldi     *ar0,r1                 ; RESULT_VALUE as the channel read it
        ldi     r1,r2
        and     0fffh,r2                ; the value
        sti     r2,*ar1
        lsh     -16,r1
        and     1fh,r1                  ; R1 = the flags
        sti     r1,*+ar1(12)
        ldi     r1,r2
        and     4,r2                    ; R2 = end of segment (flag bit 2); Z for a point record
        bned    dma_end                 ; an end record: count and segment only
        cmpi    0,r0                    ; slot: flags only?
        nop                             ; slot
        nop                             ; slot
        bne     dma_rearm               ; a point record of a terminated ray: drop it
; a point record: the normal (sign and 15-bit magnitude each), the length, the colour, the highlight
        ldi     *+ar0(1),r3             ; RESULT_NORMAL_XY
        ldi     r3,r4
        and     7fffh,r4                ; |nx|
        negi    r4,r5
        ldi     r3,r6
        and     8000h,r6                ; NZ when nx is negative
        ldine   r5,r4
        sti     r4,*+ar1(1)             ; nx
        lsh     -16,r3                  ; ny in the low half
        ldi     r3,r4
        and     7fffh,r4
        negi    r4,r5
        and     8000h,r3
        ldine   r5,r4
        sti     r4,*+ar1(2)             ; ny
        ldi     *+ar0(2),r3             ; RESULT_NORMAL_Z_LENGTH
        ldi     r3,r4
        and     7fffh,r4
        negi    r4,r5
        ldi     r3,r6
        and     8000h,r6
        ldine   r5,r4
        sti     r4,*+ar1(3)             ; nz
        lsh     -16,r3
        sti     r3,*+ar1(4)             ; the gradient length
        ldi     *+ar0(4),r3             ; RESULT_LUT: r, g, b, opacity a byte each
        ldi     r3,r4
        and     0ffh,r4
        sti     r4,*+ar1(5)             ; r
        lsh     -8,r3
        ldi     r3,r4
        and     0ffh,r4
        sti     r4,*+ar1(6)             ; g
        lsh     -8,r3
        ldi     r3,r4
        and     0ffh,r4
        sti     r4,*+ar1(7)             ; b
        lsh     -8,r3
        sti     r3,*+ar1(8)             ; opacity
        ldi     *+ar0(5),r3             ; RESULT_HIGHLIGHT (bits 31:8 read as 0)
        sti     r3,*+ar1(9)
; count and segment
dma_end:
        ldi     *+ar0(3),r3             ; RESULT_COUNT_SEGMENT
        ldi     r3,r4
        and     0ffffh,r4
        sti     r4,*+ar1(10)            ; count
        lsh     -16,r3                  ; bits 31:24 read as 0
        sti     r3,*+ar1(11)            ; segment
; the buffer is decoded: re-arm the channel (the channel has written FLUSH: the next record may come)
dma_rearm:
        ldi     *ar3,r3
        sti     r3,*ar2                 ; control: start, autoinitialising from the link pointer
        retsu
dma_handler:                            ; the channel's interrupt: nothing to save
        retiu
