; Waiting for the next result record by interrupt (dsp.result_reading interrupt): wait_record and
; idle_until_record in models/machine/ray_tracing_processor/ray_tracing_processor.cpp, as
; TMS320C40 code. The voxel processor's result-valid line is wired to one of the C40's IIOF pins:
; the CPU reads RESULT_VALUE once, and while no record is there it waits in IDLE (which sets the
; global interrupt enable, SPRU063 13, IDLE) until the line interrupts it. The handler only wakes
; it: it changes no register and no flag, so there is no context to save and restore, and RETI
; returns after the IDLE, where the loop reads RESULT_VALUE again (the record's reads are
; read_record.asm's, as with polling).
;
; In:  AR0 -> the voxel processor's registers (word addresses; RESULT_VALUE at +13)
; Out: R1 = the RESULT_VALUE word of the record at the head (read_record.asm's input).
; Paths: the record there (the read and the return), and each interrupt waited for (the read that
; found none, IDLE, the handler's RETI and the branch back); the interrupt's response before the
; handler's first instruction is not an instruction of the listing (docs/c40.md).

        .text
        .global wait_irq
        .global iiof_handler
wait_irq:
        ldi     *+ar0(13),r1            ; RESULT_VALUE; N when the head is valid
        retslt                          ; a record (bit 31 set): return with it
        idle                            ; none: wait, interrupts enabled, for the result-valid line
        br      wait_irq                ; the handler returned: read it again
iiof_handler:                           ; IIOF: the record is there; nothing to save
        retiu
