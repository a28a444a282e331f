"""refplan's wire contract: msgspec message types and the key-expression table.

Imports msgspec and the standard library only, so any process can decode any message.
Every topic is a `Topic` defined beside its type; `schemas.catalogue.TOPICS` lists them all.
"""
