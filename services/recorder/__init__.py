"""The recorder: every message on the bus, as it came, in one MCAP file per run.

Modules, in the order a message meets them: `payload` (what kind of bytes, which sim
stamp), `channels` (which MCAP channel and schema a key gets), `writer` (the MCAP file),
`service` (the bus adapter); `provenance` (the run's metadata records); `recovery` and
`summary` read a recording back, finished or not.
"""
