"""The TRKG in a Bolt graph database (FalkorDB started by ROAD, or a user's Neo4j 5).

All Cypher here is parameterised: values always travel as parameters. The only identifiers put
into query text are node labels and relationship types from the fixed whitelist in kg.model
(Cypher cannot take those as parameters); nothing from the data files or the user is ever
formatted into a query.

FalkorDB's Bolt quirks are handled by kg.falkordb_compat; rows and their mapping are kg.rows.
"""

from __future__ import annotations

import os
import threading
import time
from typing import Any, Iterable

import neo4j

from kg import conditions
from kg.falkordb_compat import (PARAMETER_BUDGET_BYTES, PARAMETER_LIMIT_BYTES, chunked, encoded_size, falkordb_escape,
                                flavour_from_components_error, split_properties)
from kg.model import (EDGE_TYPES, META_LABEL, NODE_LABELS, Article, Citation, Information, Regulation, Scene,
                      Standard, TrkgData, article_label)
from kg.retrieval import Retrieval, StoreError
from kg.rows import canonical_digest, edge_rows, node_rows, properties_of, scene_from_props, standard_from_props

DEFAULT_DATABASE = "trkg"
USER_ENV, PASSWORD_ENV, DATABASE_ENV = "ROAD_KG_USER", "ROAD_KG_PASSWORD", "ROAD_KG_DATABASE"
EDITABLE_STANDARD_FIELDS = ("condition", "role", "name")


def _label(label: str) -> str:
    if label not in NODE_LABELS and label != META_LABEL:
        raise StoreError(f"label {label!r} is not in the TRKG whitelist {NODE_LABELS}")
    return label


def _edge(edge_type: str) -> str:
    if edge_type not in EDGE_TYPES:
        raise StoreError(f"relationship type {edge_type!r} is not in the TRKG whitelist {tuple(EDGE_TYPES)}")
    return edge_type


# The text a word search looks in, per label (fixed Cypher, chosen by a whitelisted label).
SEARCH_TEXT = {
    "Scene": "n.id + ' ' + n.name + ' ' + n.tag + ' ' + n.description + ' ' + coalesce(n.sim, '')",
    "Standard": "n.id + ' ' + n.name + ' ' + n.duty + ' ' + n.term_zh",
    "Information": "n.id + ' ' + n.fact + ' ' + n.question + ' ' + n.code",
    "Article": "n.id + ' ' + n.title",
    "Regulation": "n.id + ' ' + n.short + ' ' + n.title",
}


class BoltStore:
    """The TRKG over Bolt with the official neo4j driver."""

    def __init__(self, uri: str, auth: tuple[str, str] | None = None, database: str = DEFAULT_DATABASE,
                 flavour: str | None = None):
        from kg.server import clear_stale_bolt_accept

        self.uri = uri
        self.auth = auth
        self.database = database
        host_port = uri.split("://", 1)[-1].split("/", 1)[0]
        host, _, port = host_port.rpartition(":")
        may_be_falkordb = flavour in (None, "falkordb") and port.isdigit()
        # Short acquisition timeout: a stuck connection costs seconds, not the 60 s default.
        self._session = None
        self._lock = threading.Lock()
        self.driver = neo4j.GraphDatabase.driver(uri, auth=auth, connection_acquisition_timeout=10.0,
                                                 connection_timeout=5.0, max_connection_pool_size=4)
        # Two tries: on a loaded machine the throw-away handshakes can all time out before the
        # stuck accept slot is taken, and the driver's own connection then lands in it (seen once
        # in CI as a failed `road kg query`). The second try finds the slot gone.
        for attempt in (1, 2):
            if may_be_falkordb:
                clear_stale_bolt_accept(host or "127.0.0.1", int(port))
            try:
                self.driver.verify_connectivity()
                break
            except neo4j.exceptions.AuthError as exc:
                self.driver.close()
                raise StoreError(f"cannot reach the TRKG server at {uri}: {exc}") from exc
            except Exception as exc:
                if attempt == 2:
                    self.driver.close()
                    raise StoreError(f"cannot reach the TRKG server at {uri}: {exc}") from exc
        self.flavour = flavour or self._detect_flavour()
        # FalkorDB 4.16 over Bolt has one graph, 'falkordb': explicit transactions ignore the
        # database name, and auto-commit queries that carry one land in a graph literally called
        # 'db' (measured with redis KEYS). So sessions name no database there; on Neo4j they do.
        self.session_database = None if self.flavour == "falkordb" else database

    @classmethod
    def from_env(cls, uri: str, database: str | None = None) -> "BoltStore":
        """A user's server: credentials from ROAD_KG_USER / ROAD_KG_PASSWORD, database ROAD_KG_DATABASE."""
        user, password = os.environ.get(USER_ENV), os.environ.get(PASSWORD_ENV)
        auth = (user, password or "") if user else None
        return cls(uri, auth=auth, database=database or os.environ.get(DATABASE_ENV) or "neo4j")

    def close(self) -> None:
        with self._lock:
            self._drop_session()
        self.driver.close()

    def __enter__(self) -> "BoltStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- low level ------------------------------------------------------------------------------
    def params(self, parameters: dict) -> dict:
        """Parameters made safe for the server: escaped and size-checked on FalkorDB."""
        if getattr(self, "flavour", None) == "neo4j":
            return parameters
        parameters = falkordb_escape(parameters)
        if encoded_size(parameters) > PARAMETER_LIMIT_BYTES:
            raise StoreError(f"query parameters of {encoded_size(parameters)} bytes would crash FalkorDB's Bolt server "
                             f"(ROAD sends at most {PARAMETER_LIMIT_BYTES}); shorten or split the request")
        return parameters

    def run(self, query: str, **parameters) -> list[neo4j.Record]:
        """One auto-commit query on the store's session.

        A long-lived session with auto-commit queries, rather than execute_query: FalkorDB answers
        an explicit transaction's COMMIT only after a ~40 ms delayed ACK (measured 45 ms per query
        against 1.5 ms), and a judgement makes several reads."""
        parameters = self.params(parameters)
        with self._lock:
            for attempt in (1, 2):
                try:
                    if self._session is None:
                        self._session = self.driver.session(database=self.session_database)
                    return list(self._session.run(query, parameters))
                except (neo4j.exceptions.ServiceUnavailable, neo4j.exceptions.SessionExpired):
                    self._drop_session()
                    if attempt == 2:
                        raise
        raise AssertionError("unreachable")

    def _drop_session(self) -> None:
        session, self._session = self._session, None
        if session is not None:
            try:
                session.close()
            except Exception:
                pass

    def _detect_flavour(self) -> str:
        # FalkorDB introduces itself as 'Neo4j/5.x' over Bolt, but has no dbms.components().
        try:
            with self.driver.session() as session:
                list(session.run("CALL dbms.components() YIELD name RETURN name"))
            return "neo4j"
        except neo4j.exceptions.Neo4jError as exc:
            return flavour_from_components_error(exc.code)

    # --- schema -----------------------------------------------------------------------------------
    def ensure_id_indexes(self) -> None:
        """Unique ids: a constraint on Neo4j; on FalkorDB (which rejects CREATE CONSTRAINT over Bolt)
        an index plus the duplicate check in :meth:`duplicate_ids`, with MERGE on id when loading."""
        labels = NODE_LABELS + (META_LABEL,)
        if self.flavour == "neo4j":
            for label in labels:
                self.run(f"CREATE CONSTRAINT trkg_{label.lower()}_id IF NOT EXISTS "
                         f"FOR (n:{_label(label)}) REQUIRE n.id IS UNIQUE")
            return
        existing = {(r["label"], tuple(r["properties"])) for r in self.run("CALL db.indexes()")}
        for label in labels:
            if (label, ("id",)) not in existing:
                # FalkorDB has no IF NOT EXISTS here and a second CREATE is an error, hence the check.
                self.run(f"CREATE INDEX FOR (n:{_label(label)}) ON (n.id)")

    def duplicate_ids(self) -> list[tuple[str, int]]:
        duplicates: dict[str, int] = {}
        for label in NODE_LABELS:
            for record in self.run(f"MATCH (n:{_label(label)}) WITH n.id AS id, count(*) AS copies "
                                   f"WHERE copies > 1 RETURN id, copies"):
                duplicates[record["id"]] = record["copies"]
        ids: dict[str, int] = {}
        for label in NODE_LABELS:
            for record in self.run(f"MATCH (n:{_label(label)}) RETURN n.id AS id"):
                ids[record["id"]] = ids.get(record["id"], 0) + 1
        duplicates.update({i: c for i, c in ids.items() if c > 1})
        return sorted(duplicates.items())

    # --- load -------------------------------------------------------------------------------------
    def load(self, data: TrkgData) -> dict:
        """Make the graph hold exactly ``data``: MERGE every node and edge on its key, then remove
        TRKG nodes and edges the data no longer has. Running it twice changes nothing."""
        started = time.perf_counter()
        self.ensure_id_indexes()
        nodes, edges = node_rows(data), edge_rows(data)

        def write(tx):
            for label in NODE_LABELS:
                small = [row for row in nodes[label] if encoded_size(row) <= PARAMETER_BUDGET_BYTES]
                for batch in chunked(small):
                    tx.run(f"UNWIND $rows AS row MERGE (n:{_label(label)} {{id: row.id}}) SET n = row",
                           self.params({"rows": batch})).consume()
                for row in nodes[label]:
                    if encoded_size(row) > PARAMETER_BUDGET_BYTES:
                        first, *rest = split_properties(row)
                        tx.run(f"MERGE (n:{_label(label)} {{id: $id}}) SET n = $props",
                               self.params({"id": row["id"], "props": first})).consume()
                        for part in rest:
                            tx.run(f"MATCH (n:{_label(label)} {{id: $id}}) SET n += $props",
                                   self.params({"id": row["id"], "props": part})).consume()
            for edge_type, (source, target) in EDGE_TYPES.items():
                for batch in chunked(edges[edge_type]):
                    tx.run(f"UNWIND $rows AS row MATCH (a:{_label(source)} {{id: row.src}}) "
                           f"MATCH (b:{_label(target)} {{id: row.dst}}) "
                           f"MERGE (a)-[e:{_edge(edge_type)} {{key: row.props.key}}]->(b) SET e = row.props",
                           self.params({"rows": batch})).consume()
            # Prune what the data no longer has. The stale set is computed here rather than sent as
            # a NOT IN list, which would not fit the parameter budget.
            for edge_type, (source, target) in EDGE_TYPES.items():
                present = {r["key"] for r in tx.run(f"MATCH (:{_label(source)})-[e:{_edge(edge_type)}]->"
                                                     f"(:{_label(target)}) RETURN e.key AS key")}
                stale = sorted(present - {row["props"]["key"] for row in edges[edge_type]}, key=str)
                for batch in chunked(stale):
                    tx.run(f"MATCH (:{_label(source)})-[e:{_edge(edge_type)}]->(:{_label(target)}) "
                           f"WHERE e.key IN $keys DELETE e", self.params({"keys": batch})).consume()
            for label in NODE_LABELS:
                present = {r["id"] for r in tx.run(f"MATCH (n:{_label(label)}) RETURN n.id AS id")}
                stale = sorted(present - {row["id"] for row in nodes[label]}, key=str)
                for batch in chunked(stale):
                    tx.run(f"UNWIND $ids AS id MATCH (n:{_label(label)} {{id: id}}) DETACH DELETE n",
                           self.params({"ids": batch})).consume()
            tx.run(f"MERGE (m:{META_LABEL} {{id: $id}}) SET m.version = $version, m.digest = $digest, "
                   f"m.loaded_at = $loaded_at", self.params({"id": "trkg", "version": data.version, "digest": data.digest,
                   "loaded_at": time.strftime("%Y-%m-%dT%H:%M:%S%z")})).consume()

        with self.driver.session(database=self.session_database) as session:
            session.execute_write(write)
        duplicates = self.duplicate_ids()
        if duplicates:
            raise StoreError(f"duplicate ids in the graph after load: {duplicates}")
        return {"seconds": round(time.perf_counter() - started, 3), **self.stats()}

    def content_digest(self) -> str:
        """Digest of what the graph holds now, node by node and edge by edge (see :func:`kg.rows.content_digest`).

        The meta node's digest says which data was *loaded*; this says what is there, so a standard
        rewritten behind ROAD's back (another client of the server) shows as a difference.
        """
        nodes = {label: [dict(r["p"]) for r in self.run(f"MATCH (n:{_label(label)}) RETURN properties(n) AS p")]
                 for label in NODE_LABELS}
        edges = {}
        for edge_type, (source, target) in EDGE_TYPES.items():
            edges[edge_type] = [{"src": r["src"], "dst": r["dst"], "props": dict(r["p"])} for r in self.run(
                f"MATCH (a:{_label(source)})-[e:{_edge(edge_type)}]->(b:{_label(target)}) "
                "RETURN a.id AS src, b.id AS dst, properties(e) AS p")]
        return canonical_digest(nodes, edges)

    def meta(self) -> dict | None:
        records = self.run(f"MATCH (m:{META_LABEL} {{id: $id}}) RETURN m", id="trkg")
        return properties_of(records[0]["m"]) if records else None

    def stats(self) -> dict:
        nodes: dict[str, int] = {}
        for record in self.run("MATCH (n) RETURN labels(n) AS labels, count(n) AS count"):
            for label in record["labels"]:
                nodes[label] = nodes.get(label, 0) + record["count"]
        edges = {r["type"]: r["count"] for r in self.run("MATCH ()-[e]->() RETURN type(e) AS type, count(e) AS count")}
        return {"nodes": dict(sorted(nodes.items())), "edges": dict(sorted(edges.items()))}

    # --- retrieval ------------------------------------------------------------------------------------
    # Judging reads only the properties inference needs: FalkorDB answers responses larger than a
    # few KB after a ~40 ms delay (measured: 45 ms for 8 whole Scene nodes, 1-3 ms projected).
    def sim_scenes(self, scenario: str) -> list[Scene]:
        records = self.run("MATCH (s:Scene) WHERE s.sim = $scenario "
                           "RETURN s.id AS id, s.name AS name, s.sim AS sim, s.rank AS rank, s.identify AS identify",
                           scenario=scenario)
        return [scene_from_props(dict(r)) for r in records]

    def _standards_with_edges(self, standard_records: list[tuple[dict, int]]) -> tuple[list[Standard], dict, dict]:
        ids = [p["id"] for p, _ in standard_records]
        requires: dict[str, list[tuple[int, Information]]] = {i: [] for i in ids}
        for r in self.run("MATCH (t:Standard)-[r:REQUIRES]->(i:Information) WHERE t.id IN $ids "
                          "RETURN t.id AS standard, r.order AS ord, i.id AS id, i.fact AS fact, i.scope AS scope, "
                          "i.type AS type, i.code AS code, i.source AS source", ids=ids):
            info = Information(r["id"], r["fact"], r["scope"], r["type"], r["code"], r["source"], "")
            requires[r["standard"]].append((r["ord"], info))
        cites: dict[str, list[tuple[int, Citation, str]]] = {i: [] for i in ids}
        for r in self.run("MATCH (t:Standard)-[c:CITES]->(a:Article)-[:PART_OF]->(g:Regulation) WHERE t.id IN $ids "
                          "RETURN t.id AS standard, c.order AS ord, c.paragraph AS paragraph, c.item AS item, "
                          "c.sentence AS sentence, a.id AS article, a.number AS number, a.paragraphs AS paragraphs, "
                          "g.id AS regulation, g.short AS short", ids=ids):
            citation = Citation(r["article"], r["paragraph"], r["item"], r["sentence"])
            article = Article(r["article"], r["regulation"], r["number"], tuple(r["paragraphs"]), "")
            regulation = Regulation(r["regulation"], r["short"], "", "", "")
            cites[r["standard"]].append((r["ord"] or 0, citation, article_label(article, regulation, citation)))
        standards, information, articles = [], {}, {}
        for props, _ in sorted(standard_records, key=lambda pair: pair[1]):
            sid = props["id"]
            needed = [info for _, info in sorted(requires[sid], key=lambda pair: pair[0])]
            cited = sorted(cites[sid], key=lambda triple: triple[0])
            standards.append(standard_from_props(props, tuple(c for _, c, _ in cited), tuple(i.id for i in needed)))
            information.update({info.id: info for info in needed})
            articles[sid] = [label for _, _, label in cited]
        return standards, information, articles

    _STANDARD_FIELDS = ("t.id AS id, t.name AS name, t.role AS role, t.condition AS condition, "
                        "t.precedence AS precedence, t.grade AS grade, t.score AS score")

    def retrieve(self, scene_id: str) -> Retrieval:
        scene_records = self.run("MATCH (s:Scene {id: $id}) RETURN s.id AS id, s.name AS name, s.sim AS sim, "
                                 "s.rank AS rank, s.identify AS identify", id=scene_id)
        if not scene_records:
            raise StoreError(f"no Scene {scene_id!r} in the graph at {self.uri}")
        rows = self.run(f"MATCH (s:Scene {{id: $id}})-[a:APPLIES]->(t:Standard) "
                        f"RETURN {self._STANDARD_FIELDS}, a.order AS ord", id=scene_id)
        standards, information, articles = self._standards_with_edges(
            [({k: r[k] for k in r.keys() if k != "ord"}, r["ord"]) for r in rows])
        scene = scene_from_props(dict(scene_records[0]), tuple(s.id for s in standards))
        return Retrieval(scene, standards, information, articles)

    def grading_standards(self) -> tuple[list[Standard], dict[str, list[str]]]:
        rows = self.run(f"MATCH (t:Standard) WHERE t.role = $role RETURN {self._STANDARD_FIELDS}", role="grading")
        standards, _, articles = self._standards_with_edges([(dict(r), r["precedence"]) for r in rows])
        return standards, articles

    # --- browsing -------------------------------------------------------------------------------------
    def node(self, node_id: str) -> dict | None:
        records = self.run("MATCH (n) WHERE n.id = $id RETURN labels(n) AS labels, n", id=node_id)
        if not records:
            return None
        outgoing = self.run("MATCH (n)-[e]->(m) WHERE n.id = $id RETURN type(e) AS type, m.id AS id, "
                            "labels(m) AS labels, m.name AS name, e.order AS ord", id=node_id)
        incoming = self.run("MATCH (m)-[e]->(n) WHERE n.id = $id RETURN type(e) AS type, m.id AS id, "
                            "labels(m) AS labels, m.name AS name", id=node_id)
        return {"labels": list(records[0]["labels"]), "props": properties_of(records[0]["n"]),
                "out": [dict(r) for r in outgoing], "in": [dict(r) for r in incoming]}

    def search(self, words: Iterable[str], label: str) -> list[dict]:
        """Nodes of ``label`` whose text contains every word (case-insensitive)."""
        words = [w.lower() for w in words if w]
        text = SEARCH_TEXT[_label(label)]
        records = self.run(f"MATCH (n:{label}) WHERE all(w IN $words WHERE toLower({text}) CONTAINS w) "
                           f"RETURN n ORDER BY n.id", words=words)
        return [properties_of(r["n"]) for r in records]

    def subgraph(self, scene_id: str | None = None) -> tuple[list[dict], list[dict]]:
        """Nodes {id, label, name} and edges {src, dst, type}: one scene's neighbourhood or everything."""
        if scene_id is None:
            node_records = self.run("MATCH (n) WHERE n.id IS NOT NULL RETURN n.id AS id, labels(n) AS labels, "
                                    "n.name AS name")
            edge_records = self.run("MATCH (a)-[e]->(b) RETURN a.id AS src, b.id AS dst, type(e) AS type")
        else:
            if not self.run("MATCH (s:Scene {id: $id}) RETURN s.id", id=scene_id):
                raise StoreError(f"no Scene {scene_id!r} in the graph")
            edge_records = self.run(
                "MATCH (s:Scene {id: $id})-[e]->(t) RETURN s.id AS src, t.id AS dst, type(e) AS type "
                "UNION MATCH (s:Scene {id: $id})-[:APPLIES]->(t:Standard)-[e]->(m) "
                "RETURN t.id AS src, m.id AS dst, type(e) AS type", id=scene_id)
            ids = {scene_id} | {r["src"] for r in edge_records} | {r["dst"] for r in edge_records}
            node_records = self.run("MATCH (n) WHERE n.id IN $ids RETURN n.id AS id, labels(n) AS labels, "
                                    "n.name AS name", ids=sorted(ids))
        nodes = [{"id": r["id"], "label": next((l for l in r["labels"] if l in NODE_LABELS), r["labels"][0]),
                  "name": r["name"]} for r in node_records if r["labels"] and r["labels"][0] != META_LABEL]
        edges = [{"src": r["src"], "dst": r["dst"], "type": r["type"]} for r in edge_records]
        return nodes, edges

    # --- editing ----------------------------------------------------------------------------------------
    def update_standard(self, standard_id: str, **fields: Any) -> None:
        """Change a standard in the graph (the verdict follows the graph, not the files)."""
        unknown = set(fields) - set(EDITABLE_STANDARD_FIELDS)
        if unknown:
            raise StoreError(f"cannot edit {sorted(unknown)} of a standard; editable: {EDITABLE_STANDARD_FIELDS}")
        if "condition" in fields:
            conditions.check(fields["condition"], f"Standard {standard_id}.condition")
            fields["condition"] = conditions.to_json(fields["condition"])
        if not self.run("MATCH (t:Standard {id: $id}) SET t += $fields RETURN t.id AS id", id=standard_id,
                        fields=fields):
            raise StoreError(f"no Standard {standard_id!r} in the graph")

    def remove_applies(self, scene_id: str, standard_id: str) -> int:
        records = self.run("MATCH (:Scene {id: $scene})-[e:APPLIES]->(:Standard {id: $std}) DELETE e "
                           "RETURN count(*) AS removed", scene=scene_id, std=standard_id)
        return records[0]["removed"] if records else 0
