//! Processor-in-the-loop firmware for the MPS2-AN386 (Cortex-M4F; qemu `-machine mps2-an386`):
//! guidance-core behind the `guidance_core::link` protocol on the CMSDK UART0.
//!
//! Boot: wait on the UART for a configuration blob (`guidance_core::link::decode_config`: the
//! kernel configuration and onboard tables of the mission, sent by the plant before its HELLO) and
//! build the kernel from it; then serve one session with the node semantics of [`node`], reading
//! the stream through the resynchronizing `FrameScanner`. After the STATS frame that answers BYE,
//! the firmware asks qemu to exit through semihosting (`SYS_EXIT`), the only semihosting call, off
//! the flight path; on hardware it would just idle.
#![no_std]
#![no_main]

mod meter;
mod node;
mod uart;

use cortex_m_rt::entry;
use guidance_core::link::{
    decode_config, FrameScanner, Scan, CONFIG_BLOB_LEN, CONFIG_MAGIC, MAX_FRAME_LEN,
};
use guidance_core::Guidance;
use meter::Histogram;
use node::{Action, Node, PHASES};
use uart::Uart;

/// Overrun threshold of STATS, ns of qemu virtual time (= instructions at `-icount shift=0`):
/// 64,000, the issue-12 budget of Thumb-2 instructions for the worst step.
const BUDGET_NS: u64 = 64_000;

/// Read bytes until a configuration blob decodes into a kernel.
fn receive_kernel(uart: &mut Uart, blob: &mut [u8; CONFIG_BLOB_LEN]) -> Guidance {
    loop {
        // Hunt for the magic, one byte at a time.
        let mut matched = 0;
        while matched < CONFIG_MAGIC.len() {
            let b = uart.read_byte();
            matched = if Some(&b) == CONFIG_MAGIC.get(matched) {
                matched + 1
            } else {
                usize::from(Some(&b) == CONFIG_MAGIC.first())
            };
        }
        blob[..CONFIG_MAGIC.len()].copy_from_slice(&CONFIG_MAGIC);
        for b in blob[CONFIG_MAGIC.len()..].iter_mut() {
            *b = uart.read_byte();
        }
        if let Ok((config, tables)) = decode_config(blob) {
            if let Ok(k) = Guidance::new(config, tables) {
                return k;
            }
        }
    }
}

fn send(uart: &mut Uart, node: &Node, a: &Action) -> bool {
    match a {
        Action::Reply(f) => uart.write(f),
        Action::Nothing => {}
        Action::Exit => {
            for f in node.stats_frames() {
                uart.write(&f);
            }
            return true;
        }
    }
    false
}

#[entry]
fn main() -> ! {
    // cortex-m-rt makes this a `&'static mut` (in .bss): the 80 KB of per-phase histograms
    // would not fit twice on the stack when the node is moved.
    static mut HIST: [Histogram; PHASES] = [const { Histogram::new() }; PHASES];
    let mut uart = Uart::take();
    let mut blob = [0u8; CONFIG_BLOB_LEN];
    let kernel = receive_kernel(&mut uart, &mut blob);
    let mut node = Node::new(kernel, BUDGET_NS, HIST);
    meter::start_systick();
    node.paint_stack();
    let mut scanner = FrameScanner::new();
    let mut frame = [0u8; MAX_FRAME_LEN];
    'serve: loop {
        let byte = [uart.read_byte()];
        let _ = scanner.push(&byte);
        loop {
            let action = match scanner.scan(&mut frame) {
                Scan::Frame(n) => node.handle(frame.get(..n).unwrap_or_default()),
                Scan::Skipped(n) => node.skipped(n),
                Scan::NeedMore => break,
            };
            if send(&mut uart, &node, &action) {
                break 'serve;
            }
        }
    }
    semihosting_exit()
}

/// Ask the debugger (qemu `-semihosting`) to end the run: `SYS_EXIT` (0x18) with
/// `ADP_Stopped_ApplicationExit` (0x20026). Without a debugger attached this would fault, so it
/// is only reached after the run is over.
fn semihosting_exit() -> ! {
    loop {
        // SAFETY: the semihosting call reads r0/r1 only; it does not return under qemu.
        unsafe {
            core::arch::asm!("bkpt 0xAB", in("r0") 0x18u32, in("r1") 0x20026u32);
        }
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // guidance-core is panic-free; should anything panic, stop answering (the plant then
    // reports a lost link naming the step).
    loop {
        core::hint::spin_loop();
    }
}
