//! The three transports of the HIL harness, on both sides of the link.
//!
//! * `pipe`: the node is the plant's child process; NAV frames go to its stdin, CMD frames come
//!   from its stdout. Both ends are private to the two processes.
//! * `tcp`: the node listens on its bind address (loopback by default), prints `PORT <n>` on
//!   stdout and accepts **any number** of connections, each read by its own thread: a connection
//!   is served only once it has sent a valid HELLO of the session (with the pre-shared nonce if
//!   one was given), so a client that connects first cannot take the node. When the session's
//!   connection closes, the node keeps its kernel and waits (up to [`NODE_IDLE_S`]) for the
//!   plant to reconnect with a HELLO of the same session.
//! * `udp`: the node binds its address, prints `PORT <n>`, and locks onto the address whose
//!   HELLO opened the session; datagrams from any other address are counted foreign and never
//!   answered, and a malformed or short datagram from the plant gets no reply.
//!
//! Streams are cut into frames by the resynchronizing [`FrameScanner`] on both sides, so a stray
//! or lost byte costs only the frames it touches. On the plant side a reader thread turns the
//! node's output into a channel of CRC-valid frames, so that the lockstep loop can wait with a
//! timeout; the channel disconnects when the node's output closes (the node died).

use super::error::HilError;
use super::node::{NodeAction, NodeState};
use super::Transport;
use guidance_core::link::{FrameScanner, Scan, MAX_FRAME_LEN};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{IpAddr, Shutdown, SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::process::{Child, ChildStdin};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError, Sender};
use std::time::Duration;

/// Largest datagram either side reads, bytes.
const DATAGRAM_MAX: usize = 2048;

/// How long a socket node waits for its plant (a first HELLO, the next frame, a reconnection)
/// before giving up, s.
pub const NODE_IDLE_S: u64 = 30;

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

/// What a stream reader found: a CRC-valid frame, discarded bytes, or the end of the stream.
pub(super) enum StreamEvent {
    /// A frame with a valid CRC (any kind).
    Frame(Vec<u8>),
    /// Bytes discarded by the scanner, count.
    Skipped(usize),
    /// The stream ended (or failed).
    Closed,
}

/// Read `r` to its end through a [`FrameScanner`], handing each event to `emit` (which returns
/// false to stop); ends with [`StreamEvent::Closed`].
fn scan_stream<R: Read>(mut r: R, mut emit: impl FnMut(StreamEvent) -> bool) {
    let mut sc = FrameScanner::new();
    let mut out = [0u8; MAX_FRAME_LEN];
    let mut chunk = [0u8; 512];
    loop {
        let n = match r.read(&mut chunk) {
            Ok(0) | Err(_) => break,
            Ok(n) => n,
        };
        let mut rest = chunk.get(..n).unwrap_or_default();
        while !rest.is_empty() {
            let k = sc.push(rest);
            rest = rest.get(k..).unwrap_or_default();
            loop {
                let ev = match sc.scan(&mut out) {
                    Scan::Frame(n) => StreamEvent::Frame(out.get(..n).unwrap_or_default().to_vec()),
                    Scan::Skipped(n) => StreamEvent::Skipped(n),
                    Scan::NeedMore => break,
                };
                if !emit(ev) {
                    return;
                }
            }
        }
    }
    emit(StreamEvent::Closed);
}

/// A thread reading the frames of stream `r` into a channel, until `r` ends (the channel then
/// disconnects).
fn spawn_reader<R: Read + Send + 'static>(r: R) -> Receiver<Vec<u8>> {
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        scan_stream(r, |ev| match ev {
            StreamEvent::Frame(f) => tx.send(f).is_ok(),
            StreamEvent::Skipped(_) | StreamEvent::Closed => true,
        })
    });
    rx
}

/// A thread reading the datagrams that come from `peer` on `s` into a channel (others dropped).
fn spawn_udp_reader(s: UdpSocket, peer: SocketAddr) -> Receiver<Vec<u8>> {
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        let mut buf = [0u8; DATAGRAM_MAX];
        while let Ok((n, from)) = s.recv_from(&mut buf) {
            if from != peer {
                continue;
            }
            if tx.send(buf.get(..n).unwrap_or_default().to_vec()).is_err() {
                break;
            }
        }
    });
    rx
}

/// Plant side: connect to the freshly started node `child` over `transport`, giving a socket
/// node its session nonce on stdin first; the writer and the channel of the node's frames.
pub(super) fn connect(
    transport: Transport,
    child: &mut Child,
    session: u64,
) -> Result<(Writer, Receiver<Vec<u8>>), HilError> {
    let mut stdin = child
        .stdin
        .take()
        .ok_or(HilError::NoStdio { stream: "stdin" })?;
    let stdout = child
        .stdout
        .take()
        .ok_or(HilError::NoStdio { stream: "stdout" })?;
    if transport == Transport::Pipe {
        return Ok((Writer::Pipe(stdin), spawn_reader(stdout)));
    }
    writeln!(stdin, "SESSION {session:016x}")
        .and_then(|_| stdin.flush())
        .map_err(|source| HilError::Write { transport, source })?;
    drop(stdin); // a socket node reads nothing else on its stdin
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
        Ok((Writer::Tcp(s), spawn_reader(r)))
    } else {
        let s = UdpSocket::bind("127.0.0.1:0")
            .map_err(socket("cannot bind a UDP socket on 127.0.0.1"))?;
        let r = s
            .try_clone()
            .map_err(socket("cannot clone the UDP socket"))?;
        Ok((Writer::Udp(s, addr), spawn_udp_reader(r, addr)))
    }
}

/// Read the `SESSION <16 hex digits>` line a plant writes on a socket node's stdin.
///
/// # Errors
///
/// [`HilError::SessionLine`] if the line cannot be read or is not of that form (or the nonce is
/// zero).
pub fn read_session_line(r: impl BufRead) -> Result<u64, HilError> {
    let mut line = String::new();
    let mut r = r;
    let read = r.read_line(&mut line);
    let nonce = line
        .trim()
        .strip_prefix("SESSION ")
        .and_then(|h| u64::from_str_radix(h, 16).ok())
        .filter(|&n| n != 0);
    match (read, nonce) {
        (Ok(_), Some(n)) => Ok(n),
        _ => Err(HilError::SessionLine {
            line: line.trim().to_string(),
        }),
    }
}

/// Node side: serve `st` over `transport` (bound to `bind`) until the plant says bye.
pub(super) fn serve(
    transport: Transport,
    bind: IpAddr,
    st: &mut NodeState,
) -> Result<(), HilError> {
    let io = |what: &'static str| {
        move |source| HilError::NodeIo {
            transport,
            what,
            source,
        }
    };
    match transport {
        Transport::Pipe => serve_pipe(st),
        Transport::Tcp => {
            let l = TcpListener::bind((bind, 0)).map_err(io("cannot listen"))?;
            let port = l
                .local_addr()
                .map_err(io("cannot read the listening address"))?
                .port();
            announce(transport, port)?;
            serve_tcp(st, l)
        }
        Transport::Udp => {
            let s = UdpSocket::bind((bind, 0)).map_err(io("cannot bind"))?;
            let port = s
                .local_addr()
                .map_err(io("cannot read the socket address"))?
                .port();
            announce(transport, port)?;
            serve_udp(st, &s)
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

/// Write `f` to `w` and flush.
fn write_frame<W: Write>(transport: Transport, w: &mut W, f: &[u8]) -> Result<(), HilError> {
    w.write_all(f)
        .and_then(|_| w.flush())
        .map_err(|source| HilError::NodeIo {
            transport,
            what: "cannot write a reply",
            source,
        })
}

/// Pipe: the stdin stream, scanned on this thread; replies on stdout.
fn serve_pipe(st: &mut NodeState) -> Result<(), HilError> {
    let transport = Transport::Pipe;
    let stdin = std::io::stdin();
    let mut out = std::io::stdout().lock();
    let mut result = Err(HilError::PlantGone { transport });
    scan_stream(stdin.lock(), |ev| {
        let action = match ev {
            StreamEvent::Frame(f) => st.handle(&f, true),
            StreamEvent::Skipped(n) => st.skipped(n),
            StreamEvent::Closed => return false,
        };
        match action {
            NodeAction::Reply(f) => {
                if let Err(e) = write_frame(transport, &mut out, &f) {
                    result = Err(e);
                    return false;
                }
                true
            }
            NodeAction::Nothing => true,
            NodeAction::Exit(f) => {
                result = write_frame(transport, &mut out, &f);
                false
            }
            NodeAction::Die => std::process::exit(3),
        }
    });
    result
}

/// UDP: one frame per datagram; the session's address is locked by the HELLO that opened it.
fn serve_udp(st: &mut NodeState, s: &UdpSocket) -> Result<(), HilError> {
    let transport = Transport::Udp;
    s.set_read_timeout(Some(Duration::from_secs(NODE_IDLE_S)))
        .ok();
    let mut buf = [0u8; DATAGRAM_MAX];
    let mut plant: Option<SocketAddr> = None;
    let send = |f: &[u8], to: SocketAddr| {
        s.send_to(f, to)
            .map(|_| ())
            .map_err(|source| HilError::NodeIo {
                transport,
                what: "cannot send a reply",
                source,
            })
    };
    loop {
        let (n, from) = s
            .recv_from(&mut buf)
            .map_err(|source| HilError::NoFrame { transport, source })?;
        let frame = buf.get(..n).unwrap_or_default();
        match plant {
            None if NodeState::is_hello(frame) => {
                if let Some(w) = st.hello(frame) {
                    plant = Some(from);
                    send(&w, from)?;
                }
            }
            Some(p) if p == from => match st.handle(frame, false) {
                NodeAction::Reply(r) => send(&r, from)?,
                NodeAction::Nothing => {}
                NodeAction::Exit(r) => return send(&r, from),
                NodeAction::Die => std::process::exit(3),
            },
            _ => st.foreign(),
        }
    }
}

/// An event of one TCP connection, tagged with its id.
type ConnEvent = (u64, StreamEvent);

/// Accept connections forever, each read by its own scanning thread into `tx`; the writing
/// halves go through `conns`.
fn spawn_acceptor(l: TcpListener, tx: Sender<ConnEvent>, conns: Sender<(u64, TcpStream)>) {
    std::thread::spawn(move || {
        for (s, id) in l.incoming().flatten().zip(1u64..) {
            s.set_nodelay(true).ok();
            let Ok(r) = s.try_clone() else { continue };
            if conns.send((id, s)).is_err() {
                break;
            }
            let tx = tx.clone();
            std::thread::spawn(move || scan_stream(r, |ev| tx.send((id, ev)).is_ok()));
        }
    });
}

/// TCP: many connections, one session; the session's connection may close and a new one resume
/// it with a HELLO of the same nonce.
fn serve_tcp(st: &mut NodeState, l: TcpListener) -> Result<(), HilError> {
    let transport = Transport::Tcp;
    let (tx, rx) = channel::<ConnEvent>();
    let (ctx, crx) = channel::<(u64, TcpStream)>();
    spawn_acceptor(l, tx, ctx);
    let mut conns: std::collections::HashMap<u64, TcpStream> = Default::default();
    let mut active: Option<u64> = None;
    let idle = Duration::from_secs(NODE_IDLE_S);
    loop {
        let (id, ev) = match rx.recv_timeout(idle) {
            Ok(e) => e,
            Err(RecvTimeoutError::Timeout) => {
                return Err(HilError::NoFrame {
                    transport,
                    source: std::io::ErrorKind::TimedOut.into(),
                })
            }
            Err(RecvTimeoutError::Disconnected) => return Err(HilError::PlantGone { transport }),
        };
        conns.extend(crx.try_iter());
        let action = match ev {
            StreamEvent::Closed => {
                conns.remove(&id);
                if active == Some(id) {
                    active = None; // keep the session: the plant may reconnect
                }
                continue;
            }
            StreamEvent::Frame(f) if active != Some(id) => {
                if !NodeState::is_hello(&f) {
                    st.foreign();
                    continue;
                }
                match st.hello(&f) {
                    Some(w) => {
                        if let Some(old) = active.and_then(|a| conns.remove(&a)) {
                            old.shutdown(Shutdown::Both).ok();
                        }
                        active = Some(id);
                        NodeAction::Reply(w)
                    }
                    None => {
                        if let Some(c) = conns.remove(&id) {
                            c.shutdown(Shutdown::Both).ok();
                        }
                        continue;
                    }
                }
            }
            StreamEvent::Skipped(_) if active != Some(id) => continue,
            StreamEvent::Frame(f) => st.handle(&f, true),
            StreamEvent::Skipped(n) => st.skipped(n),
        };
        let Some(w) = conns.get_mut(&id) else {
            continue;
        };
        match action {
            NodeAction::Reply(f) => {
                if write_frame(transport, w, &f).is_err() {
                    conns.remove(&id); // its reader reports the close
                }
            }
            NodeAction::Nothing => {}
            NodeAction::Exit(f) => return write_frame(transport, w, &f),
            NodeAction::Die => std::process::exit(3),
        }
    }
}
