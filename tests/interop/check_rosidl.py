#!/usr/bin/python3
"""Parses every file of idl/ with ROS 2's own IDL parser (rosidl_parser, Debian python3-rosidl).

What rosidl_generate_interfaces would reject fails here: a field name that is not snake_case, a
keyword, an unknown type, a wrong constant. Also checks that each file defines the message its
path names (pkg/msg/T.idl defines pkg::msg::T). Exit status 0 when every file parses.
"""
import pathlib
import sys

from rosidl_parser.definition import Action, Message, Service
from rosidl_parser.parser import parse_idl_file
from rosidl_parser.definition import IdlLocator


def main() -> int:
    root = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parents[2] / "idl"
    files = sorted(root.rglob("*.idl"))
    if not files:
        print(f"no .idl files under {root}")
        return 1
    failed = 0
    for path in files:
        relative = path.relative_to(root)
        try:
            idl = parse_idl_file(IdlLocator(root, relative))
            kind = relative.parts[1]
            expected = (relative.parts[0], kind, path.stem)
            if kind == "msg":
                found = idl.content.get_elements_of_type(Message)
                names = [tuple(m.structure.namespaced_type.namespaced_name()) for m in found]
                parts = [m.structure for m in found[:1]]
            elif kind == "srv":
                found = idl.content.get_elements_of_type(Service)
                names = [tuple(s.namespaced_type.namespaced_name()) for s in found]
                parts = [m.structure for s in found[:1] for m in (s.request_message, s.response_message)]
            elif kind == "action":
                found = idl.content.get_elements_of_type(Action)
                names = [tuple(a.namespaced_type.namespaced_name()) for a in found]
                parts = [m.structure for a in found[:1] for m in (a.goal, a.result, a.feedback)]
            else:
                raise ValueError(f"'{kind}' is not msg, srv or action")
            if expected not in names:
                raise ValueError(f"defines {names}, expected {expected}")
            fields = "+".join(str(len(p.members)) for p in parts)
            print(f"ok   {relative}  ({fields} fields)")
        except Exception as error:  # the parser raises many kinds; each is a failure to report
            failed += 1
            print(f"FAIL {relative}: {type(error).__name__}: {error}")
    print(f"{len(files) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
