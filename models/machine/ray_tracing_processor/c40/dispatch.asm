; The ray tracing processor's dispatch loop: frame_software's loop and record_for_head in
; models/machine/ray_tracing_processor/ray_tracing_processor.cpp, as TMS320C40 code. Two routines
; the loop calls: `dispatch` chooses the loop's next step (issue a ready trace1 first, else take
; the inbox's next message while fewer than rays_in_flight are in flight, else wait for the head
; flight's record, else idle until a message comes) and moves the queues; `record` decides what a
; record for the head flight leads to (record_for_head's tree) and moves the queues. Each returns
; its choice in R1; the routine it names (issue.asm, unpack.asm, poll.asm and read_record.asm,
; message.asm, final.asm, shade.asm and composite.asm) is the loop's next CALL.
;
; The queues are rings of slot addresses (a slot: a segment in message.asm's layout, +0..+2 its
; point, +3..+5 the increment, +6..+9 the colour, +10 the pixel, +11 the flag word: bit 0
; previewing, which is the flight's search, bit 1 terminated, bits 16-23 the hops); a ring's index
; wraps by the mask (its size a power of two). AR7 -> the loop's state:
;   +0 ready_'s size   +1 its head      +2 its tail     (trace1s after their search, waiting)
;   +3 flights_'s size +4 its head      +5 its tail     (instructions in the voxel processor)
;   +6 inbox_'s size   +7 its head                      (the I/O processor appends at its tail)
;   +8 rays_in_flight  +9 the instruction FIFO's depth  +10 the rings' mask
;   +11 ready_'s ring  +12 flights_'s ring  +13 inbox_'s ring
; AR6 -> the voxel processor's registers on P1 (word addresses: STATUS +12).
; The index arithmetic is done in R registers: a write to an auxiliary or index register holds
; up the next instructions that address memory (SPRU031 8.2.2), so only the ring's base and
; index used for the one read are loaded into AR1 and IR0, as early as the branches allow.

        .text
        .global dispatch
        .global record

; dispatch. Out: R1 = 0 idle (no flight, no message to start), 1 issue ready_'s head (TRACE1),
; 2 start the inbox's next message, 3 the same after unpacking it (it came from the ring),
; 4 wait for the head flight's record. AR0 -> the slot (1-4), R0 = the opcode (1-3: 6 SEARCH,
; 7 TRACE1) or 1 when only the record's end of segment matters (4: flags_only, read_record's R0).
; Uses R0-R7, AR0-AR2, IR0, IR1. Port accesses: STATUS once when the FIFO may be full (flights_ at
; its depth), as instruction_room reads it.
dispatch:
        ldi     *+ar7(0),r2             ; R2 = ready_.size()
        bned    dispatch_ready          ; a trace1 after its search goes first
        ldi     *+ar7(3),r3             ; slot: R3 = flights_.size()
        ldi     *+ar7(8),r0             ; slot: R0 = rays_in_flight
        ldi     *+ar7(6),r1             ; slot: R1 = inbox_.size(); Z when empty
; ready_ empty: the inbox's next message while fewer than rays_in_flight are in flight; with no
; message, as if none were free (one test for both, so every wait takes the same cycles)
        ldieq   0,r0
        cmpi    r0,r3                   ; flights_.size() against rays_in_flight (or 0)
        bged    dispatch_wait           ; the head's record, or idle
        ldi     *+ar7(4),r6             ; slot: R6 = flights_'s head (for the wait)
        ldi     *+ar7(12),ar1           ; slot: AR1 = flights_'s ring
        ldi     r6,ir0                  ; slot: IR0 = flights_'s head
; take the message: room?
        subi    1,r1                    ; R1 = inbox_.size() - 1
        ldi     *+ar7(7),r6             ; R6 = inbox_'s head
        ldi     *+ar7(9),r4             ; R4 = the FIFO's depth
        ldi     *+ar7(5),r5             ; R5 = flights_'s tail
        ldi     *+ar7(10),r7            ; R7 = the rings' mask
        ldi     *+ar7(13),ar1           ; AR1 = inbox_'s ring
        ldi     r6,ir0                  ; IR0 = inbox_'s head
        ldi     r5,ir1                  ; IR1 = flights_'s tail
        addi    1,r6
        and     r7,r6                   ; R6 = inbox_'s next head
        ldi     *+ar1(ir0),ar0          ; AR0 = inbox_.front()
        cmpi    r4,r3                   ; fewer than the FIFO holds: room without asking
        bltd    take_room
        ldi     *+ar7(12),ar2           ; slot: AR2 = flights_'s ring
        addi    1,r5                    ; slot
        nop                             ; slot
        ldi     *+ar6(12),r0            ; STATUS (instruction_room: a port access)
        and     800h,r0                 ; INSTRUCTION_FULL (bit 11): an OPCODE write would wait
        bne     dispatch_full           ; no room: the head's record first
; start the message: inbox_.pop_front(), flights_.push_back() (start_segment, issue_flight)
take_room:
        ldi     *+ar0(11),r4            ; R4 = its flag word
        sti     ar0,*+ar2(ir1)          ; flights_.push_back(the slot)
        sti     r6,*+ar7(7)             ; inbox_'s head moves on
        sti     r1,*+ar7(6)
        and     r7,r5
        sti     r5,*+ar7(5)             ; flights_'s tail moves on
        addi    1,r3
        sti     r3,*+ar7(3)             ; flights_.size() + 1
        ldi     r4,r5
        ldi     7,r0                    ; TRACE1, or SEARCH while previewing (f.search)
        and     1,r4
        ldine   6,r0
        ldi     2,r1
        lsh     -16,r5
        and     0ffh,r5                 ; the hops: NZ when it came from the ring (m.hops > 0)
        ldine   3,r1                    ; unpack it first
        retsu
; ready_'s head: room?
dispatch_ready:
        ldi     *+ar7(1),r6             ; R6 = ready_'s head
        ldi     *+ar7(5),r5             ; R5 = flights_'s tail
        ldi     *+ar7(9),r4             ; R4 = the FIFO's depth
        ldi     *+ar7(10),r7            ; R7 = the rings' mask
        ldi     *+ar7(11),ar1           ; AR1 = ready_'s ring
        ldi     r6,ir0                  ; IR0 = ready_'s head
        ldi     r5,ir1                  ; IR1 = flights_'s tail
        addi    1,r6
        and     r7,r6                   ; R6 = ready_'s next head
        cmpi    r4,r3                   ; fewer than the FIFO holds: room without asking
        bltd    ready_room
        ldi     *+ar1(ir0),ar0          ; slot: AR0 = ready_.front()
        subi    1,r2                    ; slot: ready_.size() - 1
        addi    1,r5                    ; slot
        ldi     *+ar6(12),r0            ; STATUS (instruction_room)
        and     800h,r0                 ; INSTRUCTION_FULL
        bne     dispatch_full
; issue it: ready_.pop_front(), flights_.push_back()
ready_room:
        and     r7,r5                   ; flights_'s next tail
        ldi     *+ar7(12),ar2           ; AR2 = flights_'s ring
        addi    1,r3
        ldi     7,r0                    ; TRACE1
        sti     ar0,*+ar2(ir1)          ; flights_.push_back(the slot)
        sti     r6,*+ar7(1)             ; ready_'s head moves on
        sti     r2,*+ar7(0)
        sti     r5,*+ar7(5)             ; flights_'s tail moves on
        sti     r3,*+ar7(3)             ; flights_.size() + 1
        ldi     1,r1
        retsu
; nothing to issue: the head flight's record, or idle with no flight
dispatch_full:                          ; the FIFO full: flights_'s head and ring again
        ldi     *+ar7(4),r6
        ldi     *+ar7(12),ar1
        ldi     r6,ir0
dispatch_wait:                          ; IR0 = flights_'s head, AR1 = its ring
        cmpi    0,r3
        beqd    dispatch_idle           ; flights_.empty(): wait for a message
        ldi     0,r0                    ; slot: flags_only 0, unless
        ldi     4,r1                    ; slot: wait
        nop                             ; slot
        ldi     *+ar1(ir0),ar0          ; AR0 = flights_.front()
        ldi     *+ar0(11),r2            ; (waits 2 cycles for AR0: SPRU031 8.2.2)
        and     3,r2                    ; previewing, terminated
        cmpi    2,r2                    ; a trace1 of a terminated ray: only its end matters
        ldieq   1,r0                    ; flags_only = !f.search && f.m.state.terminated
        retsu
dispatch_idle:
        ldi     0,r1
        retsu

; record: the head flight's record. In: AR0 -> the head flight's slot, AR1 -> the record
; (read_record's layout: +10 count, +12 flags: bit 2 end of segment, bit 3 threshold exceeded).
; Out: R1 = 0 dropped (a terminated ray's point), 1 a point (shade, composite), 2 forward or
; finish (message.asm, R0 = k the count), 3 the final value (final.asm), 4 issue its TRACE1
; (issue.asm, R0 = 7; the point moved to the one over the threshold), 5 its TRACE1 queued in
; ready_. Uses R0-R7, AR2, IR1. No port access.
record:
        ldi     *+ar0(11),r2            ; R2 = the flight's flag word
        ldi     *+ar1(12),r3            ; R3 = the record's flags
        ldi     1,r6
        and     r2,r6                   ; previewing: the flight is a search; Z: a trace1
        beqd    record_trace
        ldi     *+ar1(10),r0            ; slot: R0 = k, the record's count
        ldi     *+ar7(4),r5             ; slot: R5 = flights_'s head
        ldi     *+ar7(3),r4             ; slot: R4 = flights_.size()
; the search's one record: the flight leaves flights_ (pop_front)
        addi    1,r5
        and     *+ar7(10),r5
        sti     r5,*+ar7(4)
        subi    1,r4
        sti     r4,*+ar7(3)
        ldi     8,r6
        and     r3,r6                   ; threshold exceeded (bit 3)? Z: no
        beqd    record_return           ; the end of the segment: forward or finish with k (R0)
        ldi     2,r1                    ; slot
        ldi     r0,r6                   ; slot
        subi    1,r6                    ; slot: R6 = k - 1
; over the threshold: g.p = advance(g.p, d, k - 1), the point that exceeded it (as message.asm:
; the 32 LSBs of d (k - 1) added, the 23-bit sum sign-extended as the adders wrap it)
        ldi     *+ar0(3),r5
        mpyi    r6,r5
        addi    *ar0,r5
        lsh     9,r5
        ash     -9,r5
        sti     r5,*ar0                 ; x
        ldi     *+ar0(4),r5
        mpyi    r6,r5
        addi    *+ar0(1),r5
        lsh     9,r5
        ash     -9,r5
        sti     r5,*+ar0(1)             ; y
        ldi     *+ar0(5),r5
        mpyi    r6,r5
        addi    *+ar0(2),r5
        lsh     9,r5
        ash     -9,r5
        sti     r5,*+ar0(2)             ; z
        andn    1,r2                    ; previewing = false: its trace1 (g.search = false)
        sti     r2,*+ar0(11)
        ldi     *+ar7(10),r7            ; R7 = the rings' mask
        ldi     *+ar7(5),r5             ; R5 = flights_'s tail
        ldi     *+ar7(2),r6             ; R6 = ready_'s tail
        cmpi    *+ar7(9),r4             ; fewer outstanding than the FIFO holds: issue it now
        bged    record_queue            ; else it waits its turn in ready_
        ldi     *+ar7(12),ar2           ; slot: AR2 = flights_'s ring
        ldi     r5,ir1                  ; slot: IR1 = flights_'s tail
        addi    1,r5                    ; slot
; issue_flight: flights_.push_back
        and     r7,r5
        ldi     7,r0                    ; TRACE1
        sti     ar0,*+ar2(ir1)
        sti     r5,*+ar7(5)             ; flights_'s tail moves on
        addi    1,r4
        sti     r4,*+ar7(3)             ; flights_.size() + 1
        ldi     4,r1
        retsu
record_queue:
        ldi     *+ar7(11),ar2           ; AR2 = ready_'s ring
        ldi     r6,ir1                  ; IR1 = ready_'s tail
        addi    1,r6
        and     r7,r6
        sti     ar0,*+ar2(ir1)          ; ready_.push_back
        sti     r6,*+ar7(2)             ; ready_'s tail moves on
        ldi     *+ar7(0),r6
        addi    1,r6
        sti     r6,*+ar7(0)             ; ready_.size() + 1
        ldi     5,r1
record_return:
        retsu
; a trace1's record: the end of the segment, or a point
record_trace:
        ldi     4,r6
        and     r3,r6                   ; end of segment (bit 2)? Z: a point
        beqd    record_point
        ldi     2,r1                    ; slot
        addi    1,r5                    ; slot: flights_'s head (R5, the first slots), moved on
        subi    1,r4                    ; slot: flights_.size() - 1
; the end: flights_.pop_front(); a terminated ray's final value, else forward or finish with k
        and     *+ar7(10),r5
        sti     r5,*+ar7(4)
        sti     r4,*+ar7(3)
        and     2,r2                    ; terminated (bit 1)
        ldine   3,r1                    ; its final value
        retsu
; a point: a terminated ray's rest is read and dropped, else shaded and composited
record_point:
        ldi     1,r1
        and     2,r2
        ldine   0,r1
        retsu
