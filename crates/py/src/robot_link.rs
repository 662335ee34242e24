//! A Python object as a robot: the JSON-lines protocol of `mend run
//! --robot`, spoken to method calls instead of a pipe. mend's own
//! `StdioRobot` writes each command line into a [`Link`], which calls the
//! object's method at once and queues its reply line for the robot to
//! read; so a Python robot gets every check a robot on a pipe gets (reply
//! kinds, readings' times, grounding, bad readings) from the one
//! implementation of the protocol.

use crate::convert::{json_to_py, py_to_json};
use pyo3::prelude::*;
use serde_json::{json, Value};
use std::cell::RefCell;
use std::io::{self, BufRead, Read, Write};
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};

/// What the two halves of the link share: the robot, the command being
/// written, the reply waiting to be read, and the first Python exception.
pub struct Link<'a> {
    robot: Py<PyAny>,
    outgoing: Vec<u8>,
    reply: Vec<u8>,
    /// The exception a robot method raised (the run ends with it).
    pub raised: Option<PyErr>,
    interrupt: &'a AtomicBool,
}

impl<'a> Link<'a> {
    pub fn new(robot: Py<PyAny>, interrupt: &'a AtomicBool) -> Rc<RefCell<Link<'a>>> {
        Rc::new(RefCell::new(Link { robot, outgoing: Vec::new(), reply: Vec::new(), raised: None, interrupt }))
    }

    /// Answers one command line: calls the robot's method and queues the
    /// reply with the command's id.
    fn answer(&mut self, line: &[u8]) -> io::Result<()> {
        if self.interrupt.load(Ordering::Relaxed) {
            return Err(io::Error::other("interrupted (KeyboardInterrupt)"));
        }
        let command: Value = serde_json::from_slice(line).map_err(io::Error::other)?;
        let cmd = command.get("cmd").and_then(Value::as_str).unwrap_or_default().to_string();
        let id = command.get("id").cloned().unwrap_or(Value::Null);
        let reply = Python::attach(|py| {
            call(py, self.robot.bind(py), &cmd, &command).map_err(|e| {
                let text = describe(py, &e);
                (e, text)
            })
        });
        let reply = match reply {
            Ok(reply) => reply,
            Err((e, text)) => {
                self.raised = Some(e);
                return Err(io::Error::other(format!("the robot's {cmd}() raised {text}")));
            }
        };
        if let Some(mut reply) = reply {
            if let Value::Object(o) = &mut reply {
                o.insert("id".into(), id);
            }
            self.reply = serde_json::to_vec(&reply).map_err(io::Error::other)?;
            self.reply.push(b'\n');
        }
        Ok(())
    }
}

impl Link<'_> {
    /// Tells the robot to stop and that the run is over (`bye("error")`),
    /// past the protocol: after Ctrl-C or one of its methods raising, the
    /// protocol gives the connection up (it cannot tell a late reply from
    /// the next), but a Python robot is an object that can still be told,
    /// and a run that ends must not leave it driving. Best effort: the
    /// run's own error is what is raised, so what these calls raise is
    /// dropped.
    pub fn halt(&self) {
        Python::attach(|py| {
            let robot = self.robot.bind(py);
            let _ = call(py, robot, "stop", &json!({"cmd": "stop"}));
            let _ = call(py, robot, "bye", &json!({"cmd": "bye", "status": "error"}));
        });
    }
}

/// `TypeError: ...`: an exception as one line.
fn describe(py: Python<'_>, e: &PyErr) -> String {
    let name = e.get_type(py).name().map(|n| n.to_string()).unwrap_or_else(|_| "an exception".into());
    format!("{name}: {}", e.value(py))
}

/// The reply line (as JSON) to `command`, or None for `bye`, which has none.
fn call(py: Python<'_>, robot: &Bound<'_, PyAny>, cmd: &str, command: &Value) -> PyResult<Option<Value>> {
    let mut args = command.clone();
    if let Value::Object(o) = &mut args {
        o.remove("id");
        o.remove("cmd");
    }
    match cmd {
        "read" => Ok(Some(py_to_json(&robot.call_method0("read")?, "the reading read() returned")?)),
        "execute" => ack(&robot.call_method1("execute", (json_to_py(py, &args)?,))?, "execute()"),
        "stop" => ack(&robot.call_method0("stop")?, "stop()"),
        "feasible" => {
            if !robot.hasattr("feasible")? {
                return Ok(Some(json!({"feasible": null})));
            }
            let answer = robot.call_method1("feasible", (json_to_py(py, &args)?,))?;
            let answer = if answer.is_none() { Value::Null } else { Value::Bool(answer.is_truthy()?) };
            Ok(Some(json!({ "feasible": answer })))
        }
        "bye" => {
            if robot.hasattr("bye")? {
                let status = args.get("status").and_then(Value::as_str).unwrap_or("error").to_string();
                robot.call_method1("bye", (status,))?;
            }
            Ok(None)
        }
        other => Err(pyo3::exceptions::PyRuntimeError::new_err(format!("mend sent an unknown command {other:?}"))),
    }
}

/// An acknowledgement: None or True is `{"ok": true}`, False is a refusal,
/// a dict is the reply as written (`{"ok": False, "error": "why"}`).
fn ack(returned: &Bound<'_, PyAny>, method: &str) -> PyResult<Option<Value>> {
    if returned.is_none() {
        return Ok(Some(json!({"ok": true})));
    }
    if let Ok(b) = returned.extract::<bool>() {
        return Ok(Some(if b {
            json!({"ok": true})
        } else {
            json!({"ok": false, "error": format!("{method} returned False")})
        }));
    }
    Ok(Some(py_to_json(returned, &format!("the reply {method} returned"))?))
}

/// The half mend writes commands into.
pub struct Commands<'a>(pub Rc<RefCell<Link<'a>>>);

impl Write for Commands<'_> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let mut link = self.0.borrow_mut();
        link.outgoing.extend_from_slice(buf);
        while let Some(end) = link.outgoing.iter().position(|b| *b == b'\n') {
            let line: Vec<u8> = link.outgoing.drain(..=end).collect();
            link.answer(&line[..end])?;
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// The half mend reads replies from: the queued reply, moved out of the
/// link when mend starts reading it. Nothing queued reads as the end of
/// the connection.
pub struct Replies<'a> {
    pub link: Rc<RefCell<Link<'a>>>,
    buf: Vec<u8>,
    pos: usize,
}

impl<'a> Replies<'a> {
    pub fn new(link: Rc<RefCell<Link<'a>>>) -> Self {
        Replies { link, buf: Vec::new(), pos: 0 }
    }
}

impl Read for Replies<'_> {
    fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
        let available = self.fill_buf()?;
        let n = available.len().min(out.len());
        out[..n].copy_from_slice(&available[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for Replies<'_> {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        if self.pos >= self.buf.len() {
            self.buf = std::mem::take(&mut self.link.borrow_mut().reply);
            self.pos = 0;
        }
        Ok(&self.buf[self.pos..])
    }

    fn consume(&mut self, amt: usize) {
        self.pos = (self.pos + amt).min(self.buf.len());
    }
}
