; Issuing an instruction to the voxel processor through port P0: RayTracingProcessor::issue
; (models/machine/ray_tracing_processor/ray_tracing_processor.cpp) over docs/register-map.md,
; as TMS320C40 code. The six operands are coord_bits: the Q11.12 coordinate's 23 bits
; (kCoordBits), the sign extension above them cleared; OPCODE last, which copies the operands
; into the instruction FIFO.
;
; In:  AR0 -> the flight: +0 +1 +2 its point, +3 +4 +5 the increment (Q11.12, sign-extended)
;      R0  =  the opcode (6 SEARCH, 7 TRACE1, 11 LOAD THRESHOLD: common/formats.hpp)
;      R2  =  the DATA word (LOAD THRESHOLD only: the threshold)
;      AR1 -> the voxel processor's registers (word addresses: the byte offset / 4; X +0, Y +1,
;             Z +2, DX +3, DY +4, DZ +5, DATA +6, OPCODE +10)
; Out: the registers written. Uses R1, R7; AR0 advanced by 5, AR1 by 6.
; Paths: an instruction (SEARCH, TRACE1: 7 port writes), LOAD THRESHOLD (8, DATA too).

        .text
        .global issue
issue:
        ldi     -1,r7
        lsh     -9,r7                   ; R7 = 7fffffh: (1 << kCoordBits) - 1, the LSH a logical shift
; X, Y, Z, DX, DY, DZ: each coordinate masked to 23 bits and written, one port write an instruction
; (two writes to the same external bus in one cycle would wait on each other: SPRU031 8.2.3)
        and3    r7,*ar0++(1),r1
        sti     r1,*ar1++(1)            ; X = coord_bits(p.x)
        and3    r7,*ar0++(1),r1
        sti     r1,*ar1++(1)            ; Y
        and3    r7,*ar0++(1),r1
        sti     r1,*ar1++(1)            ; Z
        and3    r7,*ar0++(1),r1
        sti     r1,*ar1++(1)            ; DX = coord_bits(d.x)
        and3    r7,*ar0++(1),r1
        sti     r1,*ar1++(1)            ; DY
        and3    r7,*ar0,r1              ; dz (AND3 sets the flags: the compare comes after it)
        cmpi    11,r0                   ; LOAD THRESHOLD writes DATA first (issue's op == LoadThreshold)
        bned    issue_opcode            ; SEARCH or TRACE1: no DATA
        sti     r1,*ar1++(1)            ; slot: DZ; AR1 -> DATA
        nop                             ; slot
        nop                             ; slot
        sti     r2,*ar1                 ; DATA = the threshold
issue_opcode:
        sti     r0,*+ar1(4)             ; OPCODE: the operands into the FIFO
        retsu
