#!/usr/bin/env python3
"""Checks the deployment files in deploy/ against each other and the code.

usage: validate_deploy.py [REPO_ROOT]

Needs python3 with PyYAML (Debian: python3-yaml). Runs `systemd-analyze
verify` (and `security --offline`) on the unit when systemd-analyze exists.
No network, no cluster, no container engine. Prints every problem as
"FILE: problem" and exits 1 if there is any.
"""

import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

try:
    import yaml
except ImportError:
    sys.exit("validate_deploy: Python module 'yaml' is missing: install python3-yaml "
             "(apt-get install python3-yaml)")

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                       os.path.join(os.path.dirname(__file__), "..", ".."))
DEPLOY = os.path.join(ROOT, "deploy")
PROBLEMS = []
CHECKS = 0

# Highest acceptable `systemd-analyze security` exposure (0 best, 10 worst).
MAX_EXPOSURE = 2.5


def rel(path):
    return os.path.relpath(path, ROOT)


def check(ok, path, message):
    global CHECKS
    CHECKS += 1
    if not ok:
        PROBLEMS.append(f"{rel(path)}: {message}")
    return ok


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def seconds(text):
    """'20', '20s', '1m30s', '1min 30s', '90sec' -> seconds; None if not a duration."""
    text = str(text).strip()
    if re.fullmatch(r"\d+(\.\d+)?", text):
        return float(text)
    units = {"ms": 0.001, "s": 1, "sec": 1, "m": 60, "min": 60, "h": 3600, "hr": 3600}
    total, pos = 0.0, 0
    for m in re.finditer(r"\s*(\d+(?:\.\d+)?)\s*([a-z]+)", text):
        if m.start() != pos or m.group(2) not in units:
            return None
        total += float(m.group(1)) * units[m.group(2)]
        pos = m.end()
    return total if pos == len(text) and pos > 0 else None


# --- what the code offers ---------------------------------------------------

SERVER_MAIN = os.path.join(ROOT, "server", "server_options.cc")
SERVER_FLAGS = set(re.findall(r"add_(?:option|flag)\(\s*\"(--[a-z0-9-]+)\"", read(SERVER_MAIN)))
check(len(SERVER_FLAGS) > 5, SERVER_MAIN, "found no add_option(\"--flag\") calls to check flags against")


def flags_of(args):
    """The --flags in an argument list ('--x=1' and '--x 1' forms)."""
    return [a.split("=", 1)[0] for a in args if a.startswith("--")]


def check_flags(path, args, where):
    for flag in flags_of(args):
        check(flag in SERVER_FLAGS, path,
              f"{where}: sightlined has no flag {flag} (server/server_options.cc)")


def flag_value(args, flag):
    for i, a in enumerate(args):
        if a == flag and i + 1 < len(args):
            return args[i + 1]
        if a.startswith(flag + "="):
            return a.split("=", 1)[1]
    return None


# --- every YAML parses ------------------------------------------------------

YAML_DOCS = {}
for dirpath, _, files in os.walk(DEPLOY):
    for name in sorted(files):
        if name.endswith((".yaml", ".yml")):
            path = os.path.join(dirpath, name)
            try:
                docs = [d for d in yaml.safe_load_all(read(path)) if d is not None]
                YAML_DOCS[path] = docs
                check(docs, path, "holds no YAML document")
            except yaml.YAMLError as e:
                check(False, path, f"is not valid YAML: {e}")


# --- Dockerfile -------------------------------------------------------------

DOCKERFILE = os.path.join(DEPLOY, "container", "Dockerfile")
IMAGE_PORT = None


def dockerfile_instructions(text):
    """(INSTRUCTION, arguments) with continuation lines joined, comments dropped."""
    out, current = [], ""
    for line in text.splitlines():
        stripped = line.strip()
        if not current and (not stripped or stripped.startswith("#")):
            continue
        if current and stripped.startswith("#"):
            continue
        if stripped.endswith("\\"):
            current += stripped[:-1] + " "
            continue
        current += stripped
        word, _, rest = current.partition(" ")
        out.append((word.upper(), rest.strip()))
        current = ""
    return out


def check_dockerfile():
    global IMAGE_PORT
    if not check(os.path.isfile(DOCKERFILE), DOCKERFILE, "missing"):
        return
    ins = dockerfile_instructions(read(DOCKERFILE))
    stages = [i for i, (word, _) in enumerate(ins) if word == "FROM"]
    check(len(stages) >= 2, DOCKERFILE, f"{len(stages)} FROM stage(s), expected a builder and a runtime stage")
    if not stages:
        return
    final = ins[stages[-1]:]
    users = [arg for word, arg in final if word == "USER"]
    check(users, DOCKERFILE, "the runtime stage sets no USER (would run as root)")
    if users:
        user = users[-1].split(":")[0]
        check(user not in ("root", "0"), DOCKERFILE, f"the runtime stage runs as {users[-1]}")

    # The runtime stage installs no build packages.
    runtime_runs = " ".join(arg for word, arg in final if word == "RUN")
    dev = re.findall(r"\b[a-z0-9.+-]+-dev\b", runtime_runs)
    check(not dev, DOCKERFILE, f"the runtime stage installs development packages: {dev}")

    # ENTRYPOINT listens on all interfaces; EXPOSE matches it.
    entry = [arg for word, arg in final if word == "ENTRYPOINT"]
    if check(entry, DOCKERFILE, "the runtime stage has no ENTRYPOINT"):
        try:
            import json
            argv = json.loads(entry[-1])
        except ValueError:
            argv = shlex.split(entry[-1])
        check(argv and argv[0].endswith("/sightlined"), DOCKERFILE, "ENTRYPOINT does not run sightlined")
        check_flags(DOCKERFILE, argv[1:], "ENTRYPOINT")
        listen = flag_value(argv, "--listen") or ""
        check(listen.startswith(("0.0.0.0:", "[::]:")), DOCKERFILE,
              f"ENTRYPOINT --listen {listen or '(none)'}: a container must listen on all interfaces")
        if ":" in listen and listen.rsplit(":", 1)[1].isdigit():
            IMAGE_PORT = int(listen.rsplit(":", 1)[1])
    exposed = [p.split("/")[0] for word, arg in final if word == "EXPOSE" for p in arg.split()]
    check(IMAGE_PORT is not None and str(IMAGE_PORT) in exposed, DOCKERFILE,
          f"EXPOSE {exposed} does not include the --listen port {IMAGE_PORT}")

    # The build: Release, without tests and benchmarks, with options that exist.
    builder_runs = " ".join(arg for word, arg in ins[:stages[-1]] if word == "RUN")
    top = read(os.path.join(ROOT, "CMakeLists.txt"))
    for option in ("SIGHTLINE_BUILD_TESTS", "SIGHTLINE_BUILD_BENCH"):
        check(re.search(rf"option\(\s*{option}\b", top), os.path.join(ROOT, "CMakeLists.txt"),
              f"no option {option} (the Dockerfile sets it)")
        check(f"-D{option}=OFF" in builder_runs, DOCKERFILE, f"the build does not set -D{option}=OFF")
    check("-DCMAKE_BUILD_TYPE=Release" in builder_runs, DOCKERFILE, "the build is not Release")
    check("cmake --install" in builder_runs, DOCKERFILE, "the builder does not run cmake --install")

    # Every source folder the top CMakeLists.txt adds is copied in.
    copied = {arg.split()[0].rstrip("/") for word, arg in ins if word == "COPY" and "--from" not in arg}
    for sub in re.findall(r"add_subdirectory\(\s*([A-Za-z0-9_./-]+)", top):
        if sub in ("tests", "bench"):
            continue
        check(sub.split("/")[0] in copied, DOCKERFILE,
              f"does not COPY {sub}/, which CMakeLists.txt builds")

    # The builder installs every build package scripts/install-deps names.
    deps_file = os.path.join(ROOT, "scripts", "install-deps")
    m = re.search(r"packages=\((.*?)\)", read(deps_file), re.S)
    if check(m, deps_file, "no packages=( ... ) list found"):
        # Libraries and build tools; test and benchmark packages and run-time
        # tools (sqlite3, a PostgreSQL server for tests, ...) stay out.
        tools = {"build-essential", "cmake", "ninja-build", "pkg-config",
                 "protobuf-compiler", "protobuf-compiler-grpc"}
        test_only = {"libgtest-dev", "libgmock-dev", "libbenchmark-dev", "libclang-rt-14-dev",
                     "zlib1g-dev"}
        embedded = {"libjs-three"}  # the web console's three.js, compiled into sightlined
        wanted = [p for p in re.sub(r"#.*", "", m.group(1)).split()
                  if (p.endswith("-dev") or p in tools or p in embedded) and p not in test_only]
        builder_words = set(builder_runs.split())
        for p in wanted:
            check(p in builder_words, DOCKERFILE,
                  f"the builder does not install {p} (listed in scripts/install-deps)")


# --- systemd unit -----------------------------------------------------------

UNIT = os.path.join(DEPLOY, "systemd", "sightlined.service")
ENV_EXAMPLE = os.path.join(DEPLOY, "systemd", "sightlined.env.example")

REQUIRED_UNIT = {
    "User": "sightline", "Group": "sightline", "DynamicUser": "no",
    "NoNewPrivileges": "yes", "ProtectSystem": "strict", "ProtectHome": "yes",
    "PrivateTmp": "yes", "PrivateDevices": "yes", "ProtectKernelTunables": "yes",
    "ProtectKernelModules": "yes", "ProtectKernelLogs": "yes", "ProtectControlGroups": "yes",
    "RestrictAddressFamilies": "AF_INET AF_INET6 AF_UNIX", "CapabilityBoundingSet": "",
    "StateDirectory": "sightline", "EnvironmentFile": "-/etc/sightline/sightlined.env",
    "Restart": "on-failure", "KillSignal": "SIGTERM",
}


def parse_unit(text):
    """{key: [values]} of the [Service] section (and others), continuation lines joined."""
    entries, section = {}, None
    lines = iter(text.splitlines())
    for line in lines:
        line = line.strip()
        while line.endswith("\\"):
            line = line[:-1] + " " + next(lines, "").strip()
        if not line or line.startswith(("#", ";")):
            continue
        if line.startswith("["):
            section = line.strip("[]")
            continue
        key, _, value = line.partition("=")
        entries.setdefault((section, key.strip()), []).append(value.strip())
    return entries


def parse_env_file(text):
    env = {}
    for line in text.splitlines():
        line = line.strip()
        if line and not line.startswith("#") and "=" in line:
            key, _, value = line.partition("=")
            env[key.strip()] = value.strip().strip('"').strip("'")
    return env


def check_systemd():
    if not check(os.path.isfile(UNIT), UNIT, "missing"):
        return
    text = read(UNIT)
    unit = parse_unit(text)
    service = {k: v for (s, k), v in unit.items() if s == "Service"}
    for key, want in REQUIRED_UNIT.items():
        got = service.get(key)
        check(got is not None and got[-1] == want, UNIT,
              f"[Service] {key}={got[-1] if got else '(unset)'}, expected {key}={want}")
    check(any(v == "@system-service" for v in service.get("SystemCallFilter", [])), UNIT,
          "SystemCallFilter=@system-service missing")

    env = {}
    for assignment in service.get("Environment", []):
        for word in shlex.split(assignment):
            key, _, value = word.partition("=")
            env[key] = value
    example = {}
    if check(os.path.isfile(ENV_EXAMPLE), ENV_EXAMPLE, "missing"):
        example = parse_env_file(read(ENV_EXAMPLE))
    exec_start = service.get("ExecStart", [""])[-1]
    argv = shlex.split(exec_start)
    check(argv and argv[0] == "/usr/local/bin/sightlined", UNIT,
          f"ExecStart runs {argv[0] if argv else '(nothing)'}, expected /usr/local/bin/sightlined "
          "(cmake --install --prefix /usr/local)")
    check_flags(UNIT, argv[1:], "ExecStart")
    check_flags(ENV_EXAMPLE, shlex.split(example.get("SIGHTLINE_ARGS", "")), "SIGHTLINE_ARGS")

    # TimeoutStopSec beyond the shutdown grace, for the default and the example.
    stop = seconds(service.get("TimeoutStopSec", [""])[-1])
    if check(stop is not None, UNIT, "TimeoutStopSec unset or not a duration"):
        grace_arg = flag_value(argv, "--shutdown-grace")
        for source, values in (("Environment=", env), (rel(ENV_EXAMPLE), example)):
            grace = grace_arg
            if grace and grace.startswith("${"):
                grace = values.get(grace.strip("${}"))
            if grace is None:
                grace = "10"  # sightlined's default
            g = seconds(grace)
            check(g is not None and g < stop, UNIT,
                  f"--shutdown-grace {grace} (from {source}) is not below TimeoutStopSec={stop:g}")

    if shutil.which("systemd-analyze") is None:
        print("validate_deploy: systemd-analyze not found; unit checked by parsing only")
        return
    # verify insists that ExecStart's binary exists; give it one that does,
    # same arguments, same unit name. Any message left is a problem.
    with tempfile.TemporaryDirectory() as tmp:
        copy = os.path.join(tmp, "sightlined.service")
        with open(copy, "w", encoding="utf-8") as f:
            f.write(re.sub(r"^ExecStart=/usr/local/bin/sightlined\b", "ExecStart=/bin/true",
                           text, flags=re.M))
        r = subprocess.run(["systemd-analyze", "verify", copy], capture_output=True, text=True,
                           cwd=tmp)
        out = (r.stdout + r.stderr).strip()
        check(r.returncode == 0 and not out, UNIT,
              f"systemd-analyze verify (ExecStart=/bin/true) exit {r.returncode}: {out}")
        r = subprocess.run(["systemd-analyze", "security", "--offline=yes", copy],
                           capture_output=True, text=True, cwd=tmp)
        m = re.search(r"Overall exposure level for \S+: ([0-9.]+)", r.stdout + r.stderr)
        if m:
            check(float(m.group(1)) <= MAX_EXPOSURE, UNIT,
                  f"systemd-analyze security exposure {m.group(1)} above {MAX_EXPOSURE}")
        else:
            print("validate_deploy: systemd-analyze security --offline gave no score; skipped")


# --- compose ----------------------------------------------------------------

COMPOSE = os.path.join(DEPLOY, "compose.yaml")


def env_dict(env):
    if isinstance(env, list):
        return dict(e.split("=", 1) if "=" in e else (e, None) for e in env)
    return dict(env or {})


def check_compose():
    if not check(COMPOSE in YAML_DOCS, COMPOSE, "missing or not YAML"):
        return
    doc = YAML_DOCS[COMPOSE][0]
    services = doc.get("services") or {}
    pg = [n for n, s in services.items() if str(s.get("image", "")).startswith("postgres")]
    if not check(len(pg) == 1, COMPOSE, f"expected one postgres service, found {pg}"):
        return
    pg_name = pg[0]
    test = services[pg_name].get("healthcheck", {}).get("test")
    test = " ".join(test) if isinstance(test, list) else str(test or "")
    check("pg_isready" in test, COMPOSE, f"service {pg_name}: healthcheck does not run pg_isready")
    declared = set((doc.get("volumes") or {}).keys())
    for name, svc in services.items():
        for v in svc.get("volumes", []) or []:
            source = v.split(":")[0] if isinstance(v, str) else v.get("source")
            if source and not source.startswith((".", "/", "~")):
                check(source in declared, COMPOSE, f"service {name}: volume {source} not declared")
    check(services[pg_name].get("volumes"), COMPOSE, f"service {pg_name}: no volume for its data")

    others = [n for n in services if n != pg_name]
    check(others, COMPOSE, "no sightlined service")
    for name in others:
        svc = services[name]
        dep = svc.get("depends_on") or {}
        cond = dep.get(pg_name, {}).get("condition") if isinstance(dep, dict) else None
        check(cond == "service_healthy", COMPOSE,
              f"service {name}: depends_on {pg_name} needs condition: service_healthy (got {cond})")
        env = env_dict(svc.get("environment"))
        store = str(env.get("SIGHTLINE_STORE", ""))
        check(re.match(rf"postgres(ql)?://[^/@]+@{re.escape(pg_name)}(:\d+)?/", store), COMPOSE,
              f"service {name}: SIGHTLINE_STORE={store!r} does not point at service {pg_name}")
        pw = env.get("PGPASSWORD")
        check(svc.get("env_file") or svc.get("secrets") or (pw and "${" in str(pw)), COMPOSE,
              f"service {name}: PGPASSWORD must come from an env file, variable or secret, "
              "not a literal")
        build = svc.get("build") or {}
        if isinstance(build, dict) and build.get("dockerfile"):
            path = os.path.normpath(os.path.join(DEPLOY, build.get("context", "."), build["dockerfile"]))
            check(os.path.isfile(path), COMPOSE, f"service {name}: build dockerfile {path} missing")
        command = svc.get("command") or []
        command = shlex.split(command) if isinstance(command, str) else [str(c) for c in command]
        check_flags(COMPOSE, command, f"service {name}: command")
        grace = seconds(flag_value(command, "--shutdown-grace") or "10")
        stop = seconds(svc.get("stop_grace_period", "10s"))
        check(stop is not None and grace is not None and stop > grace, COMPOSE,
              f"service {name}: stop_grace_period {stop} s not above --shutdown-grace {grace} s")
        replicas = (svc.get("deploy") or {}).get("replicas", 1)
        for p in svc.get("ports", []) or []:
            host = str(p).rsplit(":", 1)[0]
            ports = re.findall(r"(\d+)(?:-(\d+))?$", host)
            if ports:
                low, high = ports[0]
                count = int(high) - int(low) + 1 if high else 1
                check(count >= replicas, COMPOSE,
                      f"service {name}: {replicas} replicas but {count} host port(s) in {p}")
            if IMAGE_PORT is not None:
                check(str(p).endswith(f":{IMAGE_PORT}"), COMPOSE,
                      f"service {name}: port {p} does not map the image's port {IMAGE_PORT}")


# --- Kubernetes -------------------------------------------------------------

K8S = os.path.join(DEPLOY, "k8s")
KUSTOMIZATION = os.path.join(K8S, "kustomization.yaml")
NOT_APPLIED = {"secret.example.yaml"}  # examples kustomization must not apply


def subset(small, big):
    return bool(small) and all(big.get(k) == v for k, v in small.items())


def check_k8s():
    objects = {}  # kind -> [(path, doc)]
    manifest_files = []
    for path, docs in sorted(YAML_DOCS.items()):
        if not path.startswith(K8S + os.sep) or path == KUSTOMIZATION:
            continue
        manifest_files.append(os.path.basename(path))
        for doc in docs:
            ok = check(isinstance(doc, dict) and doc.get("apiVersion") and doc.get("kind")
                       and (doc.get("metadata") or {}).get("name"), path,
                       "a document lacks apiVersion, kind or metadata.name")
            if not ok:
                continue
            check("namespace" not in doc["metadata"], path,
                  f"{doc['kind']} {doc['metadata']['name']}: sets metadata.namespace "
                  "(manifests are namespace-less)")
            objects.setdefault(doc["kind"], []).append((path, doc))

    if check(KUSTOMIZATION in YAML_DOCS, KUSTOMIZATION, "missing"):
        resources = YAML_DOCS[KUSTOMIZATION][0].get("resources") or []
        for r in resources:
            check(os.path.isfile(os.path.join(K8S, r)), KUSTOMIZATION, f"lists {r}, which does not exist")
        for f in manifest_files:
            if f in NOT_APPLIED:
                check(f not in resources, KUSTOMIZATION, f"lists {f}, an example with placeholders")
            else:
                check(f in resources, KUSTOMIZATION, f"does not list {f}")

    def one(kind):
        found = objects.get(kind, [])
        check(len(found) == 1, K8S, f"expected one {kind}, found {len(found)}")
        return found[0] if len(found) == 1 else (None, None)

    dep_path, dep = one("Deployment")
    svc_path, svc = one("Service")
    pdb_path, pdb = one("PodDisruptionBudget")
    hpa_path, hpa = one("HorizontalPodAutoscaler")
    cm_path, cm = one("ConfigMap")
    sec_path, sec = one("Secret")
    if dep is None:
        return
    spec = dep.get("spec", {})
    tmpl = spec.get("template", {})
    labels = (tmpl.get("metadata") or {}).get("labels") or {}
    check(subset(spec.get("selector", {}).get("matchLabels"), labels), dep_path,
          "spec.selector.matchLabels do not match the pod template's labels")
    replicas = spec.get("replicas", 1)
    pod = tmpl.get("spec", {})
    containers = pod.get("containers") or []
    if not check(len(containers) == 1, dep_path, f"expected one container, found {len(containers)}"):
        return
    c = containers[0]

    # Non-root, read-only, no privilege escalation.
    psc, csc = pod.get("securityContext") or {}, c.get("securityContext") or {}
    check(psc.get("runAsNonRoot") or csc.get("runAsNonRoot"), dep_path, "runAsNonRoot is not set")
    uid = csc.get("runAsUser", psc.get("runAsUser"))
    check(uid not in (None, 0), dep_path, f"runAsUser {uid}: set a non-root uid")
    check(csc.get("readOnlyRootFilesystem") is True, dep_path, "readOnlyRootFilesystem is not true")
    check(csc.get("allowPrivilegeEscalation") is False, dep_path, "allowPrivilegeEscalation is not false")
    res = c.get("resources") or {}
    check((res.get("requests") or {}).get("cpu"), dep_path, "no CPU request (the HPA needs one)")
    check((res.get("limits") or {}).get("memory"), dep_path, "no memory limit")

    # Arguments: known flags, every $(VAR) defined.
    args = [str(a) for a in c.get("args") or []]
    check_flags(dep_path, args, "args")
    cm_data = (cm or {}).get("data") or {}
    env_names = {e.get("name") for e in c.get("env") or []}
    for ref in c.get("envFrom") or []:
        if "configMapRef" in ref:
            check(cm and ref["configMapRef"].get("name") == cm["metadata"]["name"], dep_path,
                  f"envFrom configMapRef {ref['configMapRef'].get('name')} is not the ConfigMap")
            env_names |= set(cm_data)
        if "secretRef" in ref:
            check(sec and ref["secretRef"].get("name") == sec["metadata"]["name"], dep_path,
                  f"envFrom secretRef {ref['secretRef'].get('name')} is not the example Secret's name")
            env_names |= set(((sec or {}).get("stringData") or {}) | ((sec or {}).get("data") or {}))
    for a in args:
        for var in re.findall(r"\$\((\w+)\)", a):
            check(var in env_names, dep_path, f"args use $({var}), which no env or envFrom defines")
    check("SIGHTLINE_STORE" in env_names, dep_path, "SIGHTLINE_STORE is not set (env, ConfigMap or Secret)")
    for key, value in cm_data.items():
        check(isinstance(value, str), cm_path, f"data.{key} is not a string (quote it)")

    def resolve(value):
        return re.sub(r"\$\((\w+)\)", lambda m: str(cm_data.get(m.group(1), m.group(0))), value)

    # terminationGracePeriodSeconds beyond the shutdown grace.
    grace = seconds(resolve(flag_value(args, "--shutdown-grace") or "10"))
    tgp = pod.get("terminationGracePeriodSeconds", 30)
    check(grace is not None and tgp > grace, dep_path,
          f"terminationGracePeriodSeconds {tgp} is not above --shutdown-grace {grace}")

    # Probes: gRPC, on the port the Service targets, the one the image listens on.
    ports = {p.get("name"): p.get("containerPort") for p in c.get("ports") or []}
    if IMAGE_PORT is not None:
        check(IMAGE_PORT in ports.values(), dep_path,
              f"containerPorts {list(ports.values())} lack the image's --listen port {IMAGE_PORT}")
    target = None
    if svc is not None:
        sspec = svc.get("spec", {})
        check(sspec.get("type", "ClusterIP") == "ClusterIP", svc_path, "type is not ClusterIP")
        check(subset(sspec.get("selector"), labels), svc_path,
              "selector does not match the Deployment's pod labels")
        sports = sspec.get("ports") or []
        grpc = [p for p in sports if p.get("name") == "grpc"]
        if check(grpc, svc_path, "no port named grpc"):
            p = grpc[0]
            check(p.get("appProtocol") == "grpc", svc_path, "port grpc lacks appProtocol: grpc")
            t = p.get("targetPort", p.get("port"))
            target = ports.get(t) if isinstance(t, str) else t
            check(target in ports.values(), svc_path,
                  f"targetPort {t} is no containerPort of the Deployment")
    for probe in ("readinessProbe", "livenessProbe", "startupProbe"):
        spec_p = c.get(probe)
        if spec_p is None:
            check(probe == "startupProbe", dep_path, f"no {probe}")
            continue
        port = (spec_p.get("grpc") or {}).get("port")
        check(port is not None, dep_path, f"{probe} is not a grpc: probe")
        if target is not None and port is not None:
            check(port == target, dep_path, f"{probe} probes port {port}, the Service targets {target}")
    live = c.get("livenessProbe") or {}
    window = live.get("periodSeconds", 10) * live.get("failureThreshold", 3)
    check(grace is None or window > grace, dep_path,
          f"livenessProbe gives up after {window} s, within --shutdown-grace {grace} s "
          "(a draining replica reports NOT_SERVING)")

    if pdb is not None:
        pspec = pdb.get("spec", {})
        check(subset((pspec.get("selector") or {}).get("matchLabels"), labels), pdb_path,
              "selector does not match the Deployment's pod labels")
        ma = pspec.get("minAvailable")
        check(isinstance(ma, int) and ma < replicas, pdb_path,
              f"minAvailable {ma} must be an integer below the Deployment's {replicas} replicas")
    if hpa is not None:
        hspec = hpa.get("spec", {})
        ref = hspec.get("scaleTargetRef") or {}
        check(ref.get("kind") == "Deployment" and ref.get("name") == dep["metadata"]["name"]
              and ref.get("apiVersion") == "apps/v1", hpa_path,
              f"scaleTargetRef {ref} is not Deployment {dep['metadata']['name']}")
        check(hpa.get("apiVersion") == "autoscaling/v2", hpa_path, "apiVersion is not autoscaling/v2")
        lo, hi = hspec.get("minReplicas", 1), hspec.get("maxReplicas", 0)
        check(lo <= replicas <= hi, hpa_path,
              f"Deployment replicas {replicas} outside minReplicas..maxReplicas {lo}..{hi}")
        if pdb is not None:
            ma = pdb.get("spec", {}).get("minAvailable")
            check(not isinstance(ma, int) or ma < lo, hpa_path,
                  f"minReplicas {lo} not above the PDB's minAvailable {ma}: drains would block")


def main():
    for step in (check_dockerfile, check_systemd, check_compose, check_k8s):
        try:
            step()
        except Exception as e:  # a malformed file must be reported, not crash the check
            PROBLEMS.append(f"{step.__name__}: {type(e).__name__}: {e}")
    if PROBLEMS:
        for p in PROBLEMS:
            print(f"validate_deploy: {p}", file=sys.stderr)
        print(f"validate_deploy: {len(PROBLEMS)} problem(s) in {CHECKS} checks", file=sys.stderr)
        return 1
    print(f"validate_deploy: OK, {CHECKS} checks on {len(YAML_DOCS)} YAML files, the unit and the Dockerfile")
    return 0


if __name__ == "__main__":
    sys.exit(main())
