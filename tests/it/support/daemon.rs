//! A harness for the daemon's integration tests: temporary folders, a test
//! configuration with short settle and rescan times, the real binary started
//! and stopped, and looks at the folders it manages.
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// One service's folders under a temporary root. `shared` holds the inbox,
/// outbox and failed folders (shared by instances); `name` the instance's own
/// state, logs and status.
pub struct Site {
    pub root: PathBuf,
    pub name: String,
}

impl Site {
    pub fn new(root: &Path, name: &str) -> Self {
        Self {
            root: root.to_owned(),
            name: name.to_owned(),
        }
    }
    pub fn inbox(&self) -> PathBuf {
        self.root.join("inbox")
    }
    pub fn outbox(&self) -> PathBuf {
        self.root.join("outbox")
    }
    pub fn failed(&self) -> PathBuf {
        self.root.join("failed")
    }
    pub fn state(&self) -> PathBuf {
        self.root.join(&self.name).join("state")
    }
    pub fn processing(&self) -> PathBuf {
        self.state().join("processing")
    }
    pub fn archive(&self) -> PathBuf {
        self.state().join("archive")
    }
    pub fn status_file(&self) -> PathBuf {
        self.root.join(&self.name).join("status.json")
    }
    pub fn log_file(&self) -> PathBuf {
        self.root.join(&self.name).join("logs/flatcut.jsonl")
    }
    pub fn metrics_file(&self) -> PathBuf {
        self.root.join(&self.name).join("metrics/flatcut.prom")
    }
    pub fn config_file(&self) -> PathBuf {
        self.root.join(&self.name).join("flatcut.toml")
    }

    /// Writes the test configuration: settle 200 ms and rescan 1 s unless
    /// `watch` sets them, `jobs` and `watch` as the keys of those sections.
    pub fn write_config(&self, jobs: &str, watch: &str) {
        fs::create_dir_all(self.root.join(&self.name)).unwrap();
        // The test defaults, unless `watch` sets them.
        let mut watch = watch.to_owned();
        for default in ["settle_ms = 200", "rescan_s = 1"] {
            let key = default.split(' ').next().unwrap();
            if !watch.lines().any(|l| l.starts_with(key)) {
                watch = format!("{default}\n{watch}");
            }
        }
        let p = |p: PathBuf| p.display().to_string();
        let text = format!(
            "[paths]\ninbox = {:?}\noutbox = {:?}\nstate = {:?}\nfailed = {:?}\nlogs = {:?}\nstatus = {:?}\nmetrics = {:?}\n\
             [watch]\n{watch}\n\
             [jobs]\n{jobs}\n\
             [log]\nlevel = \"info\"\n",
            p(self.inbox()),
            p(self.outbox()),
            p(self.state()),
            p(self.failed()),
            p(self.root.join(&self.name).join("logs")),
            p(self.status_file()),
            p(self.metrics_file()),
        );
        fs::write(self.config_file(), text).unwrap();
    }

    /// Starts `flatcut watch` on this site's configuration.
    pub fn start(&self, fault: Option<&str>) -> Service {
        self.start_env(fault, &[])
    }

    /// [`Site::start`] with extra environment variables.
    pub fn start_env(&self, fault: Option<&str>, env: &[(&str, &str)]) -> Service {
        self.start_cmd(Command::new(env!("CARGO_BIN_EXE_flatcut")), fault, env)
    }

    /// [`Site::start`] as the unprivileged `user` (see [`service_user`]):
    /// the site's folders are handed to it first.
    pub fn start_as(&self, user: User, fault: Option<&str>) -> Service {
        self.hand_over(user);
        let mut cmd = Command::new("setpriv");
        cmd.arg(format!("--reuid={}", user.uid))
            .arg(format!("--regid={}", user.gid))
            .arg("--clear-groups")
            .arg("--")
            .arg(env!("CARGO_BIN_EXE_flatcut"));
        self.start_cmd(cmd, fault, &[])
    }

    /// Makes the site's folders the property of `user` (root stays able to
    /// drop files into the inbox, as a scanner station would).
    pub fn hand_over(&self, user: User) {
        use std::os::unix::fs::PermissionsExt;
        fs::set_permissions(&self.root, fs::Permissions::from_mode(0o755)).unwrap();
        for d in [
            self.inbox(),
            self.outbox(),
            self.failed(),
            self.state(),
            self.root.join(&self.name).join("logs"),
        ] {
            fs::create_dir_all(&d).unwrap();
        }
        let status = Command::new("chown")
            .arg("-R")
            .arg(format!("{}:{}", user.uid, user.gid))
            .arg(self.inbox())
            .arg(self.outbox())
            .arg(self.failed())
            .arg(self.root.join(&self.name))
            .status()
            .unwrap();
        assert!(status.success(), "chown failed");
    }

    fn start_cmd(&self, mut cmd: Command, fault: Option<&str>, env: &[(&str, &str)]) -> Service {
        let stderr = fs::File::create(self.root.join(&self.name).join("stderr.txt")).unwrap();
        cmd.arg("watch")
            .arg("--config")
            .arg(self.config_file())
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(stderr)
            .env_remove("NOTIFY_SOCKET")
            .env_remove("FLATCUT_FAULT_INJECT");
        if let Some(f) = fault {
            cmd.env("FLATCUT_FAULT_INJECT", f);
        }
        cmd.envs(env.iter().copied());
        let child = cmd.spawn().unwrap();
        let service = Service { child: Some(child) };
        let status = self.status_file();
        assert!(
            wait_for(Duration::from_secs(10), || read_json(&status).is_some_and(
                |s| s["pid"] == service.pid() && s["state"] == "running"
            )),
            "the service did not report ready; stderr:\n{}",
            self.stderr()
        );
        service
    }

    pub fn stderr(&self) -> String {
        fs::read_to_string(self.root.join(&self.name).join("stderr.txt")).unwrap_or_default()
    }

    pub fn status(&self) -> serde_json::Value {
        read_json(&self.status_file()).expect("status.json")
    }

    /// The published job folders (hidden build folders excluded).
    pub fn jobs(&self) -> Vec<String> {
        visible(&self.outbox())
    }

    /// Hidden entries of the outbox (build folders in progress or left over).
    pub fn hidden_in_outbox(&self) -> Vec<String> {
        names(&self.outbox())
            .into_iter()
            .filter(|n| n.starts_with('.'))
            .collect()
    }

    /// Inputs whose failure is complete: `NAME.error.json` is written last.
    pub fn failed_inputs(&self) -> Vec<String> {
        let all = visible(&self.failed());
        all.iter()
            .filter_map(|n| n.strip_suffix(".error.json"))
            .filter(|n| all.iter().any(|a| a == n))
            .map(str::to_owned)
            .collect()
    }

    /// Everything in failed/, error files included.
    pub fn failed_all(&self) -> Vec<String> {
        visible(&self.failed())
    }

    pub fn error_json(&self, name: &str) -> serde_json::Value {
        read_json(&self.failed().join(format!("{name}.error.json")))
            .unwrap_or_else(|| panic!("no error file for {name}"))
    }

    /// The `reason` of failed input `name`'s error file.
    pub fn failure_reason(&self, name: &str) -> String {
        let e = self.error_json(name);
        e["reason"]
            .as_str()
            .unwrap_or_else(|| panic!("{name}: no reason in {e}"))
            .to_owned()
    }

    /// The `input.file` of every published job's report.
    pub fn published_inputs(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .jobs()
            .iter()
            .map(|j| {
                let r = read_json(&self.outbox().join(j).join("report.json"))
                    .unwrap_or_else(|| panic!("job folder {j} has no readable report.json"));
                r["input"]["file"].as_str().unwrap().to_owned()
            })
            .collect();
        v.sort();
        v
    }

    pub fn processing_count(&self) -> usize {
        names(&self.processing()).len()
    }

    /// Copies a shared mesh into the inbox under `as_name` (write to a
    /// hidden temporary, then rename, as a well-behaved uploader does).
    pub fn drop_file(&self, from: &Path, as_name: &str) {
        let tmp = self.inbox().join(format!(".{as_name}.upload"));
        fs::copy(from, &tmp).unwrap();
        fs::rename(tmp, self.inbox().join(as_name)).unwrap();
    }

    /// [`Site::drop_file`] with the file's permission bits set to `mode`
    /// before it appears under its name.
    pub fn drop_file_mode(&self, from: &Path, as_name: &str, mode: u32) {
        use std::os::unix::fs::PermissionsExt;
        let tmp = self.inbox().join(format!(".{as_name}.upload"));
        fs::copy(from, &tmp).unwrap();
        fs::set_permissions(&tmp, fs::Permissions::from_mode(mode)).unwrap();
        fs::rename(tmp, self.inbox().join(as_name)).unwrap();
    }

    pub fn drop_bytes(&self, bytes: &[u8], as_name: &str) {
        let tmp = self.inbox().join(format!(".{as_name}.upload"));
        fs::write(&tmp, bytes).unwrap();
        fs::rename(tmp, self.inbox().join(as_name)).unwrap();
    }

    /// Creates the shared folders (for dropping files before any start).
    pub fn create_inbox(&self) {
        fs::create_dir_all(self.inbox()).unwrap();
    }
}

/// An unprivileged account to run the service as.
#[derive(Clone, Copy, Debug)]
pub struct User {
    pub uid: u32,
    pub gid: u32,
}

/// The system user `flatcut-test`, created when missing. `None`, with a
/// message naming what is missing, when the tests do not run as root or
/// `useradd`/`setpriv` are not there.
pub fn service_user() -> Option<User> {
    static USER: std::sync::OnceLock<Option<User>> = std::sync::OnceLock::new();
    *USER.get_or_init(find_or_create_user)
}

fn find_or_create_user() -> Option<User> {
    const NAME: &str = "flatcut-test";
    let skip = |what: &str| {
        eprintln!("SKIPPED: running the service as another user needs {what}");
        None
    };
    let id = |flag: &str| -> Option<u32> {
        let out = Command::new("id").arg(flag).arg(NAME).output().ok()?;
        String::from_utf8_lossy(&out.stdout).trim().parse().ok()
    };
    let me = Command::new("id").arg("-u").output().ok()?;
    if String::from_utf8_lossy(&me.stdout).trim() != "0" {
        return skip("root (to create the user and hand it the folders)");
    }
    if Command::new("setpriv").arg("--version").output().is_err() {
        return skip("setpriv (util-linux)");
    }
    if id("-u").is_none() {
        let made = Command::new("useradd")
            .args([
                "--system",
                "--no-create-home",
                "--shell",
                "/usr/sbin/nologin",
                NAME,
            ])
            .status();
        // Another test binary may have created it at the same time.
        if made.is_err() && id("-u").is_none() {
            return skip("useradd (shadow-utils), to create the user flatcut-test");
        }
    }
    Some(User {
        uid: id("-u")?,
        gid: id("-g")?,
    })
}

/// A running service; killed when dropped.
pub struct Service {
    pub child: Option<Child>,
}

impl Service {
    pub fn pid(&self) -> u32 {
        self.child.as_ref().unwrap().id()
    }

    pub fn signal(&self, sig: &str) {
        let ok = Command::new("kill")
            .arg(format!("-{sig}"))
            .arg(self.pid().to_string())
            .status()
            .unwrap()
            .success();
        assert!(ok, "kill -{sig} failed");
    }

    /// Waits for the process to exit, at most `limit`.
    pub fn wait_exit(&mut self, limit: Duration) -> Option<ExitStatus> {
        let start = Instant::now();
        while start.elapsed() < limit {
            if let Some(s) = self.child.as_mut().unwrap().try_wait().unwrap() {
                return Some(s);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        None
    }

    pub fn is_running(&mut self) -> bool {
        self.child.as_mut().unwrap().try_wait().unwrap().is_none()
    }

    /// SIGKILL, like a power cut for the process.
    pub fn kill9(&mut self) {
        let mut c = self.child.take().unwrap();
        c.kill().unwrap();
        c.wait().unwrap();
    }

    /// SIGTERM and wait (at most 15 s) for a clean exit.
    pub fn stop(&mut self) -> ExitStatus {
        self.signal("TERM");
        self.wait_exit(Duration::from_secs(15))
            .expect("service did not stop on SIGTERM")
    }
}

impl Drop for Service {
    fn drop(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

pub fn read_json(path: &Path) -> Option<serde_json::Value> {
    serde_json::from_slice(&fs::read(path).ok()?).ok()
}

pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .map(|r| {
            r.filter_map(Result::ok)
                .map(|e| e.file_name().into_string().unwrap())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

pub fn visible(dir: &Path) -> Vec<String> {
    names(dir)
        .into_iter()
        .filter(|n| !n.starts_with('.'))
        .collect()
}

/// Polls `cond` every 25 ms until it holds or `limit` passes.
pub fn wait_for(limit: Duration, mut cond: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    loop {
        if cond() {
            return true;
        }
        if start.elapsed() > limit {
            return false;
        }
        std::thread::sleep(Duration::from_millis(25));
    }
}
