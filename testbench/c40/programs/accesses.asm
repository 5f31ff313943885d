; Counting rule: what wait states apply to. Each instruction fetch (an RPTS-repeated instruction
; once) and each data access (CALL's push and RETS's pop of the return address included) is one
; access to its region, which adds that region's wait states.
        .text
        .global start
start:
        ldi     *ar0,r0                 ; fetch; a data read (AR0 -> on-chip RAM block 0)
        rpts    2                       ; fetch
        sti     r0,*ar1++               ; fetched once; three data writes (AR1 -> local memory)
        ldi     *ar2,r1                 ; fetch; a port read (AR2 -> a peripheral address)
        call    sub                     ; fetch; the push (SP -> on-chip RAM block 1)
        retsu                           ; fetch; the pop
sub:
        addi    *ar0,r1                 ; fetch; a data read
        retsu                           ; fetch; the pop
