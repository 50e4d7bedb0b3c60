/* STM32F407VG (a common Cortex-M4F): 512 KiB of the flash at 0x08000000 (the part has 1 MiB;
   any F4 with 512 KiB fits), the 128 KiB main SRAM at 0x20000000 (the 64 KiB CCM is not used). */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 512K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
