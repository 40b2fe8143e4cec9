#!/usr/bin/env python3
"""Checks the project's three dependency lists against each other and against what Debian installed:

  scripts/install_deps.sh (PACKAGES=(...), Debian package names), package.xml (ROS / rosdep keys with
  their tags), and what the code really uses: the Python modules imported by test/, scripts/ and python/ (also
  inside `python3 - <<EOF` blocks of shell scripts; a module Debian lacks: from .venv, pinned in
  python/requirements.txt), the find_package() packages and catkin COMPONENTS of
  CMakeLists.txt, and the programs the scripts and tests call. And catkin_lint -W2 finds nothing.

Each used thing is mapped to the Debian package that owns its file (dpkg -S); that package must be in
the dependency closure of install_deps.sh's list (computed from dpkg's own database, offline). Every
package of install_deps.sh must be the owner of something used ("nothing more"). Every catkin
COMPONENT and every ROS Python module must be declared in package.xml with a fitting tag (build for
CMake, exec for scripts/, test for test/), and every package.xml entry must be used.

  check_deps.py [--junit FILE]   exit 0 if all hold, 1 otherwise; one JUnit test case per check.
"""
import ast
import glob
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
PY = "/usr/bin/python3"
# The virtual environment scripts/python_env.sh makes (Debian's python3 with its site packages) and what it
# installs from PyPI: a module Debian does not have must come from there, pinned in the requirements file.
VENV_PY = os.path.join(ROOT, ".venv", "bin", "python3")
REQUIREMENTS = os.path.join(ROOT, "python", "requirements.txt")
# Modules of this repository (not from a package).
LOCAL_MODULES = {"drone_racing"} | {os.path.splitext(os.path.basename(p))[0]
                                    for p in glob.glob(os.path.join(ROOT, "scripts", "*.py"))
                                    + glob.glob(os.path.join(ROOT, "test", "**", "*.py"), recursive=True)}
# Programs that scripts/ and test/ run (beyond the shell's own); each must come from an installed package.
PROGRAMS = ["cmake", "make", "g++", "catkin_make", "roslaunch", "rostest", "rosrun", "rostopic", "rosbag",
            "rviz", "Xvfb", "xwd", "convert", "clang++", "dask-scheduler", "dask-worker", "catkin_lint", "ip"]
# Files the build links that no find_package names: the sanitizer and libFuzzer runtimes of clang
# (scripts/sanitize.sh links -fsanitize=address,undefined,fuzzer) and g++'s ThreadSanitizer runtime (the nodelets).
FILES = ["/usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a",
         "/usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.asan-x86_64.a",
         "/usr/lib/x86_64-linux-gnu/libtsan.so.*"]
# rosdep keys of package.xml that are not ROS packages: the Debian package each resolves to on bookworm.
ROSDEP_SYSTEM = {"eigen": "libeigen3-dev", "yaml-cpp": "libyaml-cpp-dev", "gtest": "libgtest-dev",
                 "opencv": "libopencv-dev", "ceres-solver": "libceres-dev", "benchmark": "libbenchmark-dev"}
# catkin's message_runtime / message_generation are CMake-only packages with no package.xml of their own.
ROS_PACKAGE_FILES = {"message_runtime": "/usr/share/message_runtime/package.xml"}


def run(cmd):
    return subprocess.run(cmd, capture_output=True, text=True).stdout


def owner(path):
    """Debian package that installed `path` (resolving symlinks), or None."""
    real = os.path.realpath(path)
    merged = [real.replace("/usr/" + d + "/", "/" + d + "/", 1) for d in ("bin", "sbin", "lib")
              if real.startswith("/usr/" + d + "/")]  # merged /usr: dpkg may know it as /bin/ip
    for p in [path, real] + merged:
        out = run(["dpkg", "-S", p])
        for line in out.splitlines():
            if ": " in line and not line.startswith("diversion"):
                return line.split(":")[0].strip()
    return None


def install_deps_packages():
    text = open(os.path.join(ROOT, "scripts", "install_deps.sh")).read()
    body = re.search(r"^PACKAGES=\((.*?)^\)", text, re.S | re.M).group(1)
    return [w for line in body.splitlines() for w in line.split("#")[0].split()]


def installed_db():
    """name -> (depends list of alternatives lists, provides set), for installed packages."""
    out = run(["dpkg-query", "-W", "-f", "${Package}\t${Status}\t${Pre-Depends}, ${Depends}\t${Provides}\n"])
    db, provides = {}, {}
    for line in out.splitlines():
        name, status, deps, prov = (line.split("\t") + ["", "", ""])[:4]
        if "install ok installed" not in status:
            continue
        alts = []
        for d in deps.split(","):
            d = d.strip()
            if d:
                alts.append([re.split(r"[ (:]", a.strip())[0] for a in d.split("|")])
        db[name] = alts
        for p in prov.split(","):
            p = re.split(r"[ (]", p.strip())[0]
            if p:
                provides.setdefault(p, []).append(name)
    return db, provides


def closure(roots, db, provides):
    seen, todo = set(), list(roots)
    while todo:
        p = todo.pop()
        if p in seen:
            continue
        seen.add(p)
        for alts in db.get(p, []):
            for a in alts:  # the first alternative that is installed (or provided)
                cands = [a] if a in db else provides.get(a, [])
                if cands:
                    todo.extend(cands)
                    break
    return seen


def python_imports():
    """module -> set of kinds ('test' or 'exec') by the folder that imports it."""
    mods = {}

    def add(tree, kind):
        for n in ast.walk(tree):
            names = []
            if isinstance(n, ast.Import):
                names = [a.name for a in n.names]
            elif isinstance(n, ast.ImportFrom) and n.module and n.level == 0:
                names = [n.module]
            for m in names:
                top = m.split(".")[0]
                if top not in sys.stdlib_module_names and top not in LOCAL_MODULES:
                    mods.setdefault(top, set()).add(kind)

    for kind, folder in (("test", "test"), ("exec", "scripts"), ("exec", "python")):
        for p in glob.glob(os.path.join(ROOT, folder, "**", "*.py"), recursive=True):
            add(ast.parse(open(p).read(), p), kind)
        if kind == "exec":  # dynamic_reconfigure's .cfg files are Python run at build time
            for p in glob.glob(os.path.join(ROOT, "cfg", "*.cfg")):
                add(ast.parse(open(p).read(), p), "build")
        for p in glob.glob(os.path.join(ROOT, folder, "**", "*.sh"), recursive=True):
            text = open(p).read()  # python3 - ... <<'EOF' ... EOF blocks
            for block in re.findall(r"python3[^\n]*<<'?(\w+)'?\n(.*?)\n\1\n", text, re.S):
                add(ast.parse(block[1], p), kind)
    return mods


def module_file(mod, python=PY):
    code = ("import importlib.util as u, sys\ns = u.find_spec(sys.argv[1])\n"
            "print(s.origin if s and s.origin not in (None, 'namespace') else "
            "(list(s.submodule_search_locations)[0] if s and s.submodule_search_locations else ''))")
    return run([python, "-c", code, mod]).strip() if os.path.exists(python) else ""


def requirements():
    """Distribution name (lower case, '-') -> pinned version, from python/requirements.txt."""
    out = {}
    for line in open(REQUIREMENTS):
        line = line.split("#")[0].strip()
        if line:
            name, version = line.split("==")
            out[name.strip().lower().replace("_", "-")] = version.strip()
    return out


def venv_query(code, *args):
    return run([VENV_PY, "-c", code, *args]).strip() if os.path.exists(VENV_PY) else ""


def cmake_packages():
    """[(package, [components])] of find_package() calls in CMakeLists.txt and the sanitizer build's."""
    text = "".join(re.sub(r"#.*", "", open(os.path.join(ROOT, f)).read())
                   for f in ("CMakeLists.txt", "test/sanitize/CMakeLists.txt", "test/sanitize/tsan/CMakeLists.txt"))
    out = []
    for args in re.findall(r"find_package\(([^)]*)\)", text):
        words = args.split()
        comps = words[words.index("COMPONENTS") + 1:] if "COMPONENTS" in words else []
        out.append((words[0], [c for c in comps if c.isidentifier()]))
    return out


def message_dependencies():
    """Packages named in generate_messages(DEPENDENCIES ...): their .msg definitions are read at build time."""
    text = re.sub(r"#.*", "", open(os.path.join(ROOT, "CMakeLists.txt")).read())
    out = []
    for args in re.findall(r"generate_messages\(([^)]*)\)", text):
        words = args.split()
        out += words[words.index("DEPENDENCIES") + 1:] if "DEPENDENCIES" in words else []
    return out


def msg_definition(pkg):
    hits = sorted(glob.glob(f"/usr/share/{pkg}/msg/*.msg"))
    return hits[0] if hits else None


def cmake_config_file(name):
    pats = [f"{name}Config.cmake", f"{name.lower()}-config.cmake", f"{name}-config.cmake", f"Find{name}.cmake"]
    for d in ["/usr/share", "/usr/lib/cmake", "/usr/lib/x86_64-linux-gnu/cmake", "/usr/lib/aarch64-linux-gnu/cmake",
              "/usr/share/cmake-3.25/Modules"]:
        for pat in pats:
            hits = glob.glob(os.path.join(d, "**", pat), recursive=True) if d != "/usr/share" else \
                glob.glob(os.path.join(d, name, "cmake", pat)) + glob.glob(os.path.join(d, "*", "cmake", pat))
            if hits:
                return sorted(hits, key=len)[0]
    return None


def package_xml():
    """rosdep key -> set of tags (build, exec, test, buildtool)."""
    tree = ET.parse(os.path.join(ROOT, "package.xml"))
    deps = {}
    tags = {"depend": {"build", "exec"}, "build_depend": {"build"}, "exec_depend": {"exec"},
            "test_depend": {"test"}, "buildtool_depend": {"buildtool"}, "build_export_depend": {"export"}}
    for el in tree.getroot():
        if el.tag in tags:
            deps.setdefault(el.text.strip(), set()).update(tags[el.tag])
    return deps


# Header folders that another ROS package installs: rosbag_storage's headers are <rosbag/...>.
INCLUDE_OWNER = {"rosbag": "rosbag_storage"}


def cpp_ros_includes():
    """ROS packages whose headers src/ includes (<pkg/...h> where /usr/share/pkg/package.xml exists)."""
    pkgs = set()
    for p in glob.glob(os.path.join(ROOT, "src", "**", "*.[ch]*"), recursive=True):
        for inc in re.findall(r"#include\s*<(\w+)/", open(p).read()):
            inc = INCLUDE_OWNER.get(inc, inc)
            if inc != "drone_racing" and os.path.exists(f"/usr/share/{inc}/package.xml"):
                pkgs.add(inc)
    return pkgs


def rosdep_to_debian(key):
    if key in ROSDEP_SYSTEM:
        return ROSDEP_SYSTEM[key]
    f = ROS_PACKAGE_FILES.get(key, f"/usr/share/{key}/package.xml")
    if os.path.exists(f):
        return owner(f)
    if run(["dpkg-query", "-W", "-f", "${Status}", key]).find("install ok installed") >= 0:
        return key  # a rosdep key that is the Debian package's own name (python3-numpy, ...)
    return None


def core_layering():
    """The modules of src/core include each other along a DAG (no module includes a header of one that includes
    it back, directly or through others) and none includes a ROS header."""
    core = os.path.join(ROOT, "src", "core")
    deps, errs = {}, []
    for mod in sorted(os.listdir(core)):
        for f in glob.glob(os.path.join(core, mod, "*.*")):
            for line in open(f):
                m = re.match(r'\s*#include\s*[<"]([a-z_0-9]+)/', line)
                if not m:
                    continue
                inc = m.group(1)
                if os.path.isdir(os.path.join(core, inc)):
                    if inc != mod:
                        deps.setdefault(mod, set()).add(inc)
                elif inc in ("ros", "nodelet", "pluginlib", "tf2_ros", "drone_racing") or inc.endswith("_msgs"):
                    errs.append(f"{os.path.relpath(f, ROOT)} includes the ROS header <{inc}/...>")
    def reach(a, seen):
        for b in deps.get(a, ()):
            if b not in seen:
                seen.add(b)
                reach(b, seen)
        return seen
    for a in sorted(deps):
        if a in reach(a, set()):
            errs.append(f"src/core/{a} includes a module that includes it back: {' '.join(sorted(deps[a]))}")
    return errs


def main():
    junit = sys.argv[sys.argv.index("--junit") + 1] if "--junit" in sys.argv else None
    cases = {}  # name -> list of failure lines
    listed = install_deps_packages()
    db, provides = installed_db()
    closed = closure(listed, db, provides)
    used_pkgs = {}  # Debian package -> what uses it

    def need(what, pkg, case):
        if pkg is None:
            cases[case].append(f"{what}: no installed Debian package provides it (not installed?)")
        elif pkg not in closed:
            cases[case].append(f"{what}: provided by {pkg}, which scripts/install_deps.sh does not install")
        else:
            used_pkgs.setdefault(pkg, []).append(what)

    xml = package_xml()
    declared = set()

    cases["python_imports_installed"] = []
    cases["package_xml_declares_python_ros_modules"] = []
    cases["venv_has_requirements"] = []
    pinned = requirements()
    venv_site = venv_query("import site; print(site.getsitepackages()[0])")
    for mod, kinds in sorted(python_imports().items()):
        f = module_file(mod)
        if not f and venv_site and module_file(mod, VENV_PY).startswith(venv_site):  # from PyPI, in .venv
            dist = venv_query("import importlib.metadata as m, sys; print(m.packages_distributions()[sys.argv[1]][0])", mod)
            if dist.lower().replace("_", "-") not in pinned:
                cases["venv_has_requirements"].append(f"python module '{mod}' ({dist}) is in .venv but not pinned in "
                                                      "python/requirements.txt")
            continue
        need(f"python module '{mod}'", owner(f) if f else None, "python_imports_installed")
        # ROS modules (rospy, rostest, *_msgs, ...): their ROS package is in package.xml with the right tag.
        ros_pkg = mod if os.path.exists(f"/usr/share/{mod}/package.xml") else None
        if ros_pkg:
            declared.add(ros_pkg)
            have = xml.get(ros_pkg, set())
            for k in kinds:
                ok = "exec" in have or (k == "test" and "test" in have)
                if not ok:
                    cases["package_xml_declares_python_ros_modules"].append(
                        f"'{mod}' imported by {'test/' if k == 'test' else 'scripts/'} but package.xml has no "
                        f"{'test_depend/exec_depend' if k == 'test' else 'exec_depend'} on {ros_pkg}")

    # python/requirements.txt: each pinned version is what .venv has, made by `python3 -m venv` (ensurepip) with
    # Debian's site packages.
    for name, version in sorted(pinned.items()):
        have = venv_query("import importlib.metadata as m, sys; print(m.version(sys.argv[1]))", name)
        if have != version:
            cases["venv_has_requirements"].append(f"{name}=={version} of python/requirements.txt: .venv has "
                                                  f"{have or 'none'} (scripts/python_env.sh makes it)")
    cfg = os.path.join(ROOT, ".venv", "pyvenv.cfg")
    if not os.path.exists(cfg) or "include-system-site-packages = true" not in open(cfg).read():
        cases["venv_has_requirements"].append(".venv is missing or made without --system-site-packages")
    f = module_file("ensurepip")
    need("python module 'ensurepip' (python3 -m venv)", owner(f) if f else None, "python_imports_installed")

    cases["cmake_packages_installed"] = []
    cases["package_xml_declares_catkin_components"] = []
    for name, comps in cmake_packages():
        f = cmake_config_file(name)
        need(f"find_package({name})", owner(f) if f else None, "cmake_packages_installed")
        for c in comps if name == "catkin" else []:
            f = cmake_config_file(c)
            need(f"catkin component {c}", owner(f) if f else None, "cmake_packages_installed")
            declared.add(c)
            if "build" not in xml.get(c, set()):
                cases["package_xml_declares_catkin_components"].append(
                    f"catkin component {c} has no depend/build_depend in package.xml")
    for pkg in message_dependencies():  # ros-*-msgs: the .msg files (lib*-msgs-dev has only headers)
        f = msg_definition(pkg)
        need(f"message definitions of {pkg} (generate_messages)", owner(f) if f else None, "cmake_packages_installed")
    # catkin_add_gtest builds GoogleTest from its sources.
    need("GoogleTest sources (catkin_add_gtest)",
         owner("/usr/src/googletest") if os.path.exists("/usr/src/googletest") else None, "cmake_packages_installed")

    comps = {c for name, cs in cmake_packages() if name == "catkin" for c in cs}
    for inc in sorted(cpp_ros_includes() - comps):
        cases["package_xml_declares_catkin_components"].append(
            f"src/ includes <{inc}/...> but {inc} is not a catkin COMPONENT in CMakeLists.txt")

    cases["programs_installed"] = []
    for prog in PROGRAMS:
        path = run(["bash", "-c", f"PATH=/usr/bin:/bin:/usr/sbin:/sbin command -v {prog}"]).strip()
        need(f"program {prog}", owner(path) if path else None, "programs_installed")

    for pattern in FILES:
        hits = sorted(glob.glob(pattern))
        need(f"file {pattern}", owner(hits[-1]) if hits else None, "programs_installed")

    cases["package_xml_entries_installed_and_used"] = []
    for key, tags in sorted(xml.items()):
        deb = rosdep_to_debian(key)
        if deb is None:
            cases["package_xml_entries_installed_and_used"].append(f"package.xml '{key}': no installed Debian package")
        elif deb not in closed:
            cases["package_xml_entries_installed_and_used"].append(
                f"package.xml '{key}' ({deb}) is not installed by scripts/install_deps.sh")
        else:
            used_pkgs.setdefault(deb, []).append(f"package.xml {key}")

    # package.xml <-> install_deps.sh: the Debian packages of package.xml's keys (and, for a key whose
    # Python module the code imports, that module's package) are exactly install_deps.sh's list.
    cases["install_deps_matches_package_xml"] = []
    imports = python_imports()
    cmake_names = {n for n, cs in cmake_packages() for n in [n] + cs}
    derived = {"build-essential"}  # the C++ toolchain has no rosdep key
    for key in xml:
        deb = rosdep_to_debian(key)
        if deb:
            derived.add(deb)
        if key in imports:  # its Python module (python3-*-msgs beside lib*-msgs-dev)
            f = module_file(key)
            if f and owner(f):
                derived.add(owner(f))
        if key in message_dependencies() and msg_definition(key):  # ros-*-msgs beside lib*-msgs-dev
            derived.add(owner(msg_definition(key)))
        if key in cmake_names:  # its CMake config (librostest-dev beside python3-rostest)
            f = cmake_config_file(key)
            if f and owner(f):
                derived.add(owner(f))
    for p in sorted(derived - set(listed)):
        cases["install_deps_matches_package_xml"].append(f"{p}: from package.xml, missing in install_deps.sh")
    for p in sorted(set(listed) - derived):
        cases["install_deps_matches_package_xml"].append(f"{p}: in install_deps.sh, from no package.xml key")

    cases["install_deps_nothing_more"] = []
    for p in listed:
        if p not in db:
            cases["install_deps_nothing_more"].append(f"{p}: listed in install_deps.sh but not installed")
        elif p not in used_pkgs:  # a metapackage is kept only if it is what brings something used
            lost = set(used_pkgs) & (closure([p], db, provides) - closure([q for q in listed if q != p], db, provides))
            if not lost:
                cases["install_deps_nothing_more"].append(
                    f"{p}: listed in install_deps.sh but nothing imports, links or runs a file of it")

    # catkin_lint at its most verbose level, every problem (notices too) counted: the build files follow
    # catkin's rules (dependencies exported, everything executable installed). The clone's folder name is
    # whoever cloned it's choice (package_path_name).
    cases["catkin_lint"] = []
    out = subprocess.run(["catkin_lint", "-W2", "--strict", "--offline", "--ignore", "package_path_name", ROOT],
                         capture_output=True, text=True)
    problems = [l for l in (out.stdout + out.stderr).splitlines() if l.startswith("drone_racing:")]
    if out.returncode != 0 or problems:
        cases["catkin_lint"] += problems or [f"catkin_lint exit code {out.returncode}: {out.stderr.strip()}"]

    cases["core_layering"] = core_layering()

    failed = 0
    for name, errs in cases.items():
        print(f"[deps] {name}: {'ok' if not errs else 'FAILED'}")
        for e in errs:
            print(f"[deps]   {e}")
        failed += bool(errs)
    if junit:
        suite = ET.Element("testsuite", name="dependencies", tests=str(len(cases)), failures=str(failed), errors="0")
        for name, errs in cases.items():
            tc = ET.SubElement(suite, "testcase", classname="dependencies", name=name)
            if errs:
                ET.SubElement(tc, "failure", message=errs[0]).text = "\n".join(errs)
        os.makedirs(os.path.dirname(os.path.abspath(junit)), exist_ok=True)
        ET.ElementTree(suite).write(junit)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
