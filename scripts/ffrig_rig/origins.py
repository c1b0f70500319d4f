"""A process's error in a session's rig.toml, shown at the user's own line. rig.toml is written
anew by ffrig-config (the user's file with the overrides applied), so its lines are not the
user's: ffrig-config --origins records, for every value it wrote, the user's FILE:LINE:COL (or
the --set that gave it), and `locate` turns "SESSION/rig.toml:37:8" in a process's message into
"stage.toml:36:8 (rig.toml:37:8 in the session)". Nothing else in the message is touched."""
import json
import re


class Origins:
    def __init__(self, config, origins_file, header_lines):
        self.config = config
        self.by_place = {}
        self.by_line = {}
        if origins_file is None:
            return
        try:
            with open(origins_file) as f:
                rows = json.load(f)
        except (OSError, ValueError):
            return
        for r in rows:  # places in ffrig-config's text; rig.toml has the header lines above it
            line = r["line"] + header_lines
            self.by_place[(line, r["column"])] = r["from"]
            self.by_line.setdefault(line, r["from"])

    def where(self, line, column):
        """The user's place of rig.toml's LINE:COL, or None if no value starts on that line."""
        return self.by_place.get((line, column)) or self.by_line.get(line)

    def locate(self, text):
        """`text` with every rig.toml:LINE[:COL] that has an origin named at the origin."""
        pattern = re.compile(re.escape(self.config) + r":(\d+)(?::(\d+))?")

        def mapped(m):
            line, column = int(m.group(1)), int(m.group(2) or 0)
            origin = self.where(line, column)
            return f"{origin} (the session's {m.group(0)})" if origin else m.group(0)
        return pattern.sub(mapped, text)
