//! The three transports of the HIL harness, on both sides of the link.
//!
//! * `pipe`: the node is the plant's child process; NAV frames go to its stdin, CMD frames come
//!   from its stdout.
//! * `tcp`: the node listens on `127.0.0.1:0`, prints `PORT <n>` on stdout and accepts one
//!   connection; both directions are fixed-length frame streams (NAV/BYE 92 bytes, CMD/STATS 112
//!   bytes), so a corrupted byte never desynchronises the framing.
//! * `udp`: the node binds `127.0.0.1:0`, prints `PORT <n>` and answers each datagram (one frame)
//!   to its sender.
//!
//! On the plant side a reader thread turns the node's output into a channel of frames, so that
//! the lockstep loop can wait with a timeout; the channel disconnects when the node's output
//! closes (the node died), which the plant reports at once.

use super::error::HilError;
use super::node::{NodeAction, NodeState};
use super::Transport;
use guidance_core::link::{CMD_FRAME_LEN, NAV_FRAME_LEN};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::process::{Child, ChildStdin};
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;

/// Largest datagram either side reads, bytes.
const DATAGRAM_MAX: usize = 2048;

/// How long a UDP node waits for the plant's next frame before giving up, s.
const UDP_NODE_IDLE_S: u64 = 30;

/// The plant's writing end of the link.
pub(super) enum Writer {
    /// The node's stdin.
    Pipe(ChildStdin),
    /// The TCP stream to the node.
    Tcp(TcpStream),
    /// A UDP socket and the node's address.
    Udp(UdpSocket, SocketAddr),
}

impl Writer {
    /// Write one whole frame (one datagram on UDP).
    pub(super) fn send(&mut self, frame: &[u8]) -> std::io::Result<()> {
        match self {
            Writer::Pipe(w) => {
                w.write_all(frame)?;
                w.flush()
            }
            Writer::Tcp(s) => s.write_all(frame),
            Writer::Udp(s, a) => s.send_to(frame, *a).map(|_| ()),
        }
    }
}

/// A thread reading fixed-length frames of `len` bytes from `r` into a channel, until `r` ends.
fn spawn_reader<R: Read + Send + 'static>(mut r: R, len: usize) -> Receiver<Vec<u8>> {
    let (tx, rx) = channel();
    std::thread::spawn(move || loop {
        let mut buf = vec![0u8; len];
        if r.read_exact(&mut buf).is_err() || tx.send(buf).is_err() {
            break;
        }
    });
    rx
}

/// A thread reading datagrams from `s` into a channel.
fn spawn_udp_reader(s: UdpSocket) -> Receiver<Vec<u8>> {
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        let mut buf = [0u8; DATAGRAM_MAX];
        while let Ok((n, _)) = s.recv_from(&mut buf) {
            if tx.send(buf[..n].to_vec()).is_err() {
                break;
            }
        }
    });
    rx
}

/// Plant side: connect to the freshly started node `child` over `transport`; the writer and the
/// channel of the node's frames.
pub(super) fn connect(
    transport: Transport,
    child: &mut Child,
) -> Result<(Writer, Receiver<Vec<u8>>), HilError> {
    let stdin = child
        .stdin
        .take()
        .ok_or(HilError::NoStdio { stream: "stdin" })?;
    let stdout = child
        .stdout
        .take()
        .ok_or(HilError::NoStdio { stream: "stdout" })?;
    if transport == Transport::Pipe {
        return Ok((Writer::Pipe(stdin), spawn_reader(stdout, CMD_FRAME_LEN)));
    }
    let mut line = String::new();
    BufReader::new(stdout)
        .read_line(&mut line)
        .map_err(|source| HilError::PortRead { transport, source })?;
    let port: u16 = line
        .trim()
        .strip_prefix("PORT ")
        .and_then(|p| p.parse().ok())
        .ok_or_else(|| HilError::PortLine {
            transport,
            line: line.trim().to_string(),
        })?;
    let addr = SocketAddr::from(([127, 0, 0, 1], port));
    drop(stdin); // a socket node does not read its stdin
    let socket = |what: &'static str| {
        move |source| HilError::Socket {
            transport,
            what,
            source,
        }
    };
    if transport == Transport::Tcp {
        let s = TcpStream::connect(addr).map_err(|source| HilError::Connect { addr, source })?;
        s.set_nodelay(true).ok();
        let r = s
            .try_clone()
            .map_err(socket("cannot clone the TCP stream"))?;
        Ok((Writer::Tcp(s), spawn_reader(r, CMD_FRAME_LEN)))
    } else {
        let s = UdpSocket::bind("127.0.0.1:0")
            .map_err(socket("cannot bind a UDP socket on 127.0.0.1"))?;
        let r = s
            .try_clone()
            .map_err(socket("cannot clone the UDP socket"))?;
        Ok((Writer::Udp(s, addr), spawn_udp_reader(r)))
    }
}

/// Node side: serve `st` over `transport` until the plant says bye or closes the link.
pub(super) fn serve(transport: Transport, st: &mut NodeState) -> Result<(), HilError> {
    let io = |what: &'static str| {
        move |source| HilError::NodeIo {
            transport,
            what,
            source,
        }
    };
    match transport {
        Transport::Pipe => {
            let stdin = std::io::stdin();
            let stdout = std::io::stdout();
            serve_stream(transport, st, stdin.lock(), stdout.lock())
        }
        Transport::Tcp => {
            let l = TcpListener::bind("127.0.0.1:0").map_err(io("cannot listen on 127.0.0.1"))?;
            let port = l
                .local_addr()
                .map_err(io("cannot read the listening address"))?
                .port();
            announce(transport, port)?;
            let (s, _) = l.accept().map_err(io("cannot accept the plant"))?;
            s.set_nodelay(true).ok();
            let r = s.try_clone().map_err(io("cannot clone the TCP stream"))?;
            serve_stream(transport, st, r, s)
        }
        Transport::Udp => {
            let s = UdpSocket::bind("127.0.0.1:0").map_err(io("cannot bind 127.0.0.1"))?;
            let port = s
                .local_addr()
                .map_err(io("cannot read the socket address"))?
                .port();
            announce(transport, port)?;
            // A node whose plant vanished must not wait forever.
            s.set_read_timeout(Some(Duration::from_secs(UDP_NODE_IDLE_S)))
                .ok();
            let mut buf = [0u8; DATAGRAM_MAX];
            loop {
                let (n, from) = s
                    .recv_from(&mut buf)
                    .map_err(|source| HilError::NoFrame { transport, source })?;
                match st.handle(&buf[..n]) {
                    NodeAction::Reply(r) => {
                        s.send_to(&r, from).map_err(io("cannot send a reply"))?;
                    }
                    NodeAction::Nothing => {}
                    NodeAction::Exit(r) => {
                        s.send_to(&r, from).map_err(io("cannot send the stats"))?;
                        return Ok(());
                    }
                    NodeAction::Die => std::process::exit(3),
                }
            }
        }
    }
}

/// Print `PORT <port>` on stdout for the plant.
fn announce(transport: Transport, port: u16) -> Result<(), HilError> {
    let mut out = std::io::stdout();
    writeln!(out, "PORT {port}")
        .and_then(|_| out.flush())
        .map_err(|source| HilError::NodeIo {
            transport,
            what: "cannot announce the port",
            source,
        })
}

/// Serve fixed-length NAV/BYE frames read from `r`, replies written to `w`.
fn serve_stream<R: Read, W: Write>(
    transport: Transport,
    st: &mut NodeState,
    mut r: R,
    mut w: W,
) -> Result<(), HilError> {
    let mut buf = [0u8; NAV_FRAME_LEN];
    let mut write = |f: &[u8]| {
        w.write_all(f)
            .and_then(|_| w.flush())
            .map_err(|source| HilError::NodeIo {
                transport,
                what: "cannot write a reply",
                source,
            })
    };
    loop {
        if r.read_exact(&mut buf).is_err() {
            return Ok(()); // the plant closed the link
        }
        match st.handle(&buf) {
            NodeAction::Reply(f) => write(&f)?,
            NodeAction::Nothing => {}
            NodeAction::Exit(f) => {
                write(&f)?;
                return Ok(());
            }
            NodeAction::Die => std::process::exit(3),
        }
    }
}
