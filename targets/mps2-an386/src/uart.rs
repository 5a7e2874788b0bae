//! Polling driver of the CMSDK APB UART0 of the MPS2-AN386 (base `0x4000_4000`; ARM CMSDK
//! technical reference, "UART"): DATA at +0x0, STATE at +0x4 (bit 0 TX buffer full, bit 1 RX
//! buffer full), CTRL at +0x8 (bit 0 TX enable, bit 1 RX enable), BAUDDIV at +0x10 (≥ 16). No
//! interrupts: the firmware is a lockstep node and only ever waits for the next byte.

use core::ptr::{read_volatile, write_volatile};

const BASE: usize = 0x4000_4000;
const DATA: *mut u32 = BASE as *mut u32;
const STATE: *mut u32 = (BASE + 0x4) as *mut u32;
const CTRL: *mut u32 = (BASE + 0x8) as *mut u32;
const BAUDDIV: *mut u32 = (BASE + 0x10) as *mut u32;
const TX_FULL: u32 = 1 << 0;
const RX_FULL: u32 = 1 << 1;

/// The UART0 of the board (one instance: [`Uart::take`] is called once, by `main`).
pub struct Uart(());

impl Uart {
    /// Enable UART0's transmitter and receiver (baud divisor 16; qemu ignores the rate).
    pub fn take() -> Self {
        // SAFETY: UART0 registers are valid MMIO on this board and only this driver uses them.
        unsafe {
            write_volatile(BAUDDIV, 16);
            write_volatile(CTRL, 0b11);
        }
        Uart(())
    }

    /// Wait for one received byte.
    pub fn read_byte(&mut self) -> u8 {
        // SAFETY: as in `take`.
        unsafe {
            while read_volatile(STATE) & RX_FULL == 0 {}
            (read_volatile(DATA) & 0xFF) as u8
        }
    }

    /// Send `bytes`, waiting for room before each one.
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            // SAFETY: as in `take`.
            unsafe {
                while read_volatile(STATE) & TX_FULL != 0 {}
                write_volatile(DATA, u32::from(b));
            }
        }
    }
}
