#!/usr/bin/env python3
"""The README and the commands' --help agree (issue 20, item 5).

    readme_flags_test.py AVPUPPET README.md

- A flag on a README line that runs a command (`avpuppet CMD ...`, in a code block or in
  backticks) must be in that command's --help.
- Any other flag the README names must be in some command's --help.
- Every flag of the user-facing commands' --help is named somewhere in the README (-o for
  --output; --help, --quiet and --version go without saying).
Each problem is printed with its README line; the test fails if there is any.
"""
import re
import subprocess
import sys

FLAG = re.compile(r"(?<![\w-])(--[a-z][a-z0-9-]*)")
# The commands whose every flag a user should find in the README.
USER_COMMANDS = ["puppet", "live", "render", "track", "params", "stimuli", "analyze", "annotate",
                 "select-frames", "train-model", "train-prior", "train-appearance",
                 "experiment serve", "experiment export", "experiment status", "batch"]
GOES_WITHOUT_SAYING = {"--help", "--quiet", "--version"}


def help_text(binary, command):
    result = subprocess.run([binary] + command.split() + ["--help"], capture_output=True,
                            text=True, check=False)
    if result.returncode != 0:
        sys.exit(f"readme_flags_test: `avpuppet {command} --help` exited {result.returncode}")
    return result.stdout


def subcommands(text):
    """The names listed under "Subcommands:" (or a grouped list) of a --help text."""
    return re.findall(r"^  ([a-z][a-z-]+) {2,}", text, re.M)


def main():
    binary, readme_path = sys.argv[1], sys.argv[2]
    readme = open(readme_path, encoding="utf-8").read()
    helps = {}
    for command in subcommands(help_text(binary, "")):
        text = help_text(binary, command)
        helps[command] = set(FLAG.findall(text))
        for sub in subcommands(text.split("Subcommands:", 1)[1]) if "Subcommands:" in text else []:
            helps[f"{command} {sub}"] = set(FLAG.findall(help_text(binary, f"{command} {sub}")))
    every_flag = set().union(*helps.values())
    # Longest first, so that "experiment serve" wins over "experiment".
    names = sorted(helps, key=len, reverse=True)
    command_at = re.compile(r"avpuppet (" + "|".join(re.escape(n) for n in names) + r")\b")

    problems = []
    in_code = False
    for number, line in enumerate(readme.splitlines(), 1):
        if line.lstrip().startswith("```"):
            in_code = not in_code
            continue
        for flag in FLAG.findall(line):
            if flag not in every_flag:
                problems.append(f"README.md:{number}: {flag} is in no command's --help")
        # What runs a command: a code block's line, or a `...` span, that starts with it.
        runs = [line.strip()] if in_code else re.findall(r"`([^`]*)`", line)
        for text in runs:
            running = command_at.match(re.sub(r"^(\S*/)?(?=avpuppet )", "", text))
            if not running:
                continue
            for flag in FLAG.findall(text.split("#", 1)[0]):
                if flag in every_flag and flag not in helps[running.group(1)]:
                    problems.append(f"README.md:{number}: {flag} is not in "
                                    f"`avpuppet {running.group(1)} --help`")
    named = set(FLAG.findall(readme))
    for command in USER_COMMANDS:
        if command not in helps:
            problems.append(f"{command}: no such command in `avpuppet --help`")
            continue
        for flag in sorted(helps[command] - named - GOES_WITHOUT_SAYING):
            if flag == "--output" and re.search(r"(?<![\w-])-o\b", readme):
                continue
            problems.append(f"`avpuppet {command} --help` has {flag}, which the README never names")
    for problem in problems:
        print(problem)
    print(f"readme_flags_test: {len(helps)} commands, {len(named)} flags named in the README, "
          f"{len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
