/* MPS2-AN386 (Cortex-M4F FPGA image; qemu -machine mps2-an386): the code runs from the 4 MB ZBT
   SSRAM1 at 0x0000_0000 (the board's "flash"), data and stack in the SSRAM2/3 at 0x2000_0000.
   We declare a real-M4F-sized part of each (512 KB flash, 128 KB RAM) so the footprint check is
   meaningful; the stack grows down from the top of RAM. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 512K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
