//! A reader that gives up after a timeout, for streams that have no
//! timeout of their own (mend's stdin, a pipe): a thread reads ahead in
//! chunks and the robot waits on the channel between them at most the
//! timeout. TCP uses the socket's own read timeout instead.

use std::io::{self, Read};
use std::sync::mpsc::{sync_channel, Receiver, RecvTimeoutError};
use std::time::Duration;

/// Chunks read ahead before the thread waits for mend to catch up: a robot
/// that floods the stream fills this much memory, no more.
const CHUNKS_AHEAD: usize = 16;
const CHUNK: usize = 8192;

/// A [`Read`] over another reader whose every `read` waits at most the
/// timeout for data, then fails with [`io::ErrorKind::TimedOut`].
pub struct TimedReader {
    chunks: Receiver<io::Result<Vec<u8>>>,
    chunk: Vec<u8>,
    taken: usize,
    timeout: Option<Duration>,
    ended: bool,
}

impl TimedReader {
    /// Reads `inner` on a thread of its own; `None` waits without limit.
    /// The thread ends at the end of `inner`, on its first error, or once
    /// this reader is dropped and its next chunk has nowhere to go.
    pub fn spawn<R: Read + Send + 'static>(mut inner: R, timeout: Option<Duration>) -> TimedReader {
        let (send, chunks) = sync_channel(CHUNKS_AHEAD);
        std::thread::spawn(move || loop {
            let mut chunk = vec![0; CHUNK];
            let chunk = match inner.read(&mut chunk) {
                Ok(n) => {
                    chunk.truncate(n);
                    Ok(chunk)
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => Err(e),
            };
            let last = !matches!(&chunk, Ok(c) if !c.is_empty());
            if send.send(chunk).is_err() || last {
                break;
            }
        });
        TimedReader { chunks, chunk: Vec::new(), taken: 0, timeout, ended: false }
    }
}

impl Read for TimedReader {
    fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
        if self.taken == self.chunk.len() {
            if self.ended {
                return Ok(0);
            }
            let next = match self.timeout {
                Some(t) => self.chunks.recv_timeout(t),
                None => self.chunks.recv().map_err(|_| RecvTimeoutError::Disconnected),
            };
            match next {
                Ok(Ok(chunk)) => {
                    self.ended = chunk.is_empty();
                    self.chunk = chunk;
                    self.taken = 0;
                }
                Ok(Err(e)) => {
                    self.ended = true;
                    return Err(e);
                }
                Err(RecvTimeoutError::Timeout) => return Err(io::ErrorKind::TimedOut.into()),
                Err(RecvTimeoutError::Disconnected) => {
                    self.ended = true;
                    return Ok(0);
                }
            }
        }
        let n = out.len().min(self.chunk.len() - self.taken);
        out[..n].copy_from_slice(&self.chunk[self.taken..self.taken + n]);
        self.taken += n;
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{BufRead, BufReader, Write};
    use std::os::unix::net::UnixStream;

    #[test]
    fn data_passes_through_and_silence_times_out() {
        let (mut robot, ours) = UnixStream::pair().unwrap();
        let mut reader = BufReader::new(TimedReader::spawn(ours, Some(Duration::from_millis(100))));
        robot.write_all(b"one\ntwo\n").unwrap();
        let mut line = String::new();
        reader.read_line(&mut line).unwrap();
        assert_eq!(line, "one\n");
        line.clear();
        reader.read_line(&mut line).unwrap();
        assert_eq!(line, "two\n");
        let e = reader.read_line(&mut String::new()).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::TimedOut);
        drop(robot);
        assert_eq!(reader.read_line(&mut String::new()).unwrap(), 0);
    }
}
