# openapi.yaml: the REST API of the Pond render server (`pond serve`).
openapi: 3.1.0
info:
  title: Pond render server
  version: "1"
  description: |
    Renders caustics of a pond (Trendall & Stewart, EGWR 2000) and serves the
    shared live ponds of the WebSocket protocol (proto/ws/README.md).
    When the server has a token (--token or POND_TOKEN; or, on an address
    beyond loopback without one, a random token it makes at start and logs
    with the URL that carries it, unless --no-auth: docs/server.md), /api/*
    and /metrics need `Authorization: Bearer TOKEN` (or `?token=`), and /ws
    the token in its query or hello; /livez, /readyz and the web client do
    not. Checked by a real validator (tests/browser/openapi.test.mjs), the
    server's answers against it. Every response says which method and backend ran in
    X-Pond-Method and X-Pond-Backend (renders). Errors are JSON:
    {"error":{"code","message","field"}}; `message` reads "<field>: <reason>".
    Limits: bodies <= 1 MiB (413), REST grid <= 2048, 100 impulses/s per
    client address (429), 16 renders queued (503 busy).
servers:
  - url: http://127.0.0.1:8080
components:
  securitySchemes:
    token: {type: http, scheme: bearer}
  schemas:
    error:
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [code, message, field]
          properties:
            code: {type: string, example: bad_request}
            message: {type: string, example: "light.elevation: must be in (0, 90], got 100"}
            field: {type: string, example: light.elevation}
    render_body:
      description: |
        A scene (proto/scene.schema.json; every key optional, defaults as
        `pond render`) plus three keys of the request:
      allOf:
        - {$ref: "../proto/scene.schema.json"}
        - type: object
          properties:
            format: {type: string, enum: [png, png-index, png16, npy], default: png,
                     description: "png: 8-bit tone-mapped RGB; png-index: the same pixels as 8-bit grey indices into the tone ramp that X-Pond-Ramp gives (caustics and height views; a quarter of png's bytes, docs/frames.md); png16: 16-bit grey round(E/E_flat*16384); npy: float32 E in W/m^2. Overrides Accept."}
            view: {type: string, enum: [caustics, height, scene], default: caustics,
                   description: "scene: the pool in 3D from the scene's camera (docs/scene-view.md), png only"}
            size: {type: string, pattern: "^[0-9]+x[0-9]+$", default: "512x384",
                   description: "the scene view's WxH, each 16..2048"}
            heightfield:
              description: |
                Replaces the wave model; its size sets the grid (<= 2048). Either
                a base64 string of a .npy file (float32 or float64, square, C
                order, a[j][i] with row j = y) or a nested array [[...], ...] of
                N rows of N numbers, metres.
              oneOf:
                - {type: string, format: byte}
                - {type: array, items: {type: array, items: {type: number}}}
    impulse:
      type: object
      required: [x, y]
      additionalProperties: false
      properties:
        x: {type: number, minimum: 0, maximum: 1}
        y: {type: number, minimum: 0, maximum: 1}
        strength: {type: number, minimum: -10, maximum: 10, default: 1}
        tag: {type: integer}
    pond:
      type: object
      properties:
        name: {type: string}
        viewers: {type: integer}
        frame: {type: integer}
        time: {type: number}
        impulses: {type: array, items: {type: integer}}
        fps: {type: number}
        render_ms: {type: number}
        schedule: {type: object, description: "lane, share, fps_asked, fps, cost_ms, why_lower: as in the WebSocket stats message (proto/ws)"}
        scene: {type: object, description: "only in GET /api/v1/ponds/{name}"}
  headers:
    method: {schema: {type: string}, description: "reference | exact | splat | paper | paper8"}
    backend: {schema: {type: string}, description: "cpu | gl"}
    passes: {schema: {type: string}, description: "name=ms, ... of every pass run"}
  responses:
    image:
      description: The render, byte-identical to `pond render` of the same scene on the same backend.
      headers:
        X-Pond-Method: {$ref: "#/components/headers/method"}
        X-Pond-Backend: {$ref: "#/components/headers/backend"}
        X-Pond-Passes: {$ref: "#/components/headers/passes"}
        X-Pond-Grid: {schema: {type: integer}}
        X-Pond-Render-Ms: {schema: {type: number}}
        X-Pond-Work: {schema: {type: string}, description: "sources=N, source_cells=X, pairs=Y: the estimate admission judged"}
        X-Pond-Ramp:
          description: |
            format png-index only: base64 of 768 bytes, the 256 RGB colours of
            the view's tone ramp, index 0 first; png's pixel is ramp[index],
            exactly (the live ramp8 frames' `ramps` of proto/ws).
          schema: {type: string, pattern: "^[A-Za-z0-9+/]{1024}$"}
      content:
        image/png: {schema: {type: string, format: binary}}
        application/x-npy: {schema: {type: string, format: binary}}
    error:
      description: |
        An error naming the field. Quoted client bytes that are not UTF-8
        appear as U+FFFD. 500 internal_error: the request made the server
        fail in a way it did not foresee (logged); the server keeps serving.
      content:
        application/json: {schema: {$ref: "#/components/schemas/error"}}
security:
  - token: []
paths:
  /api/v1/render:
    post:
      summary: Render a scene
      requestBody:
        required: true
        content:
          application/json: {schema: {$ref: "#/components/schemas/render_body"}}
      parameters:
        - {name: Accept, in: header, schema: {type: string}, description: "application/x-npy selects npy when the body has no format"}
      description: |
        The body is JSON nested at most 64 levels deep (arrays and objects);
        deeper is refused with 400 bad_json, field body, before it is parsed.

        Work admitted by its cost (server/render_cost.h): before it runs, a
        render's work is estimated: the heightfield's wave sources x cells
        (after the per-source rule of MODEL.md section 2) and, for exact and
        reference, the cell x floor-point pairs. Above
        limits.rest_max_source_cells (default 2e10) or limits.rest_max_pairs
        (default 5e8) it is refused at once with 413 too_much_work, field
        impulses (or grid) or method, the estimate and the limit in the
        message. The estimate is in the answer's X-Pond-Work header.
        A render still running after limits.rest_deadline_s (default 30 s)
        is abandoned: 503 deadline, and its work is freed. Renders run in the
        background lane, at low priority, beside the live ponds; on a
        software GL (llvmpipe) that lane renders with the CPU backend
        (X-Pond-Backend: cpu).
      responses:
        "200": {$ref: "#/components/responses/image"}
        "400": {$ref: "#/components/responses/error"}
        "401": {$ref: "#/components/responses/error"}
        "413": {$ref: "#/components/responses/error"}
        "500": {$ref: "#/components/responses/error"}
        "503": {$ref: "#/components/responses/error"}
    get:
      summary: Render the default scene with a few values changed
      description: |
        Every query parameter sets one scene value as `pond render --set` does:
        grid, method, time, depth, width, kernel, and the aliases elevation,
        azimuth, irradiance, pattern (light.*), scattering, extinction, ior
        (water.*); any dotted path (effects.fresnel=false) works too. format
        and view as in the POST body.
        Keys and values are percent-decoded and must then be UTF-8; a
        malformed escape or bytes that are not UTF-8 get 400, field query.
      parameters:
        - {name: grid, in: query, schema: {type: integer, minimum: 1, maximum: 2048}}
        - {name: method, in: query, schema: {type: string, enum: [reference, exact, splat, paper, paper8]}}
        - {name: time, in: query, schema: {type: number}}
        - {name: elevation, in: query, schema: {type: number}}
        - {name: azimuth, in: query, schema: {type: number}}
        - {name: depth, in: query, schema: {type: number}}
        - {name: format, in: query, description: "as the POST body's format", schema: {type: string, enum: [png, png-index, png16, npy]}}
        - {name: view, in: query, schema: {type: string, enum: [caustics, height, scene]}}
        - {name: size, in: query, description: "the scene view's WxH, each 16..2048 (default 512x384)", schema: {type: string}}
      responses:
        "200": {$ref: "#/components/responses/image"}
        "400": {$ref: "#/components/responses/error"}
        "401": {$ref: "#/components/responses/error"}
        "413": {$ref: "#/components/responses/error"}
        "503": {$ref: "#/components/responses/error"}
    head:
      summary: What a GET of the same query would answer, without rendering
      description: |
        Answered from the request's checks and its cost estimate alone:
        nothing is rendered. The status and the headers of the GET
        (Content-Type, X-Pond-Method, X-Pond-Backend, X-Pond-Grid,
        X-Pond-Format, X-Pond-View, X-Pond-Work, X-Pond-Ramp), without the ones only a
        render gives (Content-Length, X-Pond-Render-Ms, X-Pond-Passes), and no body.
        Every GET of this API also answers HEAD (the GET's headers, no body).
      responses:
        "200": {description: The headers of the render a GET would make}
        "400": {$ref: "#/components/responses/error"}
        "401": {$ref: "#/components/responses/error"}
        "413": {$ref: "#/components/responses/error"}
        "503": {$ref: "#/components/responses/error"}
  /api/v1/ponds:
    head:
      summary: The GET's headers, no body
      responses:
        "200": {description: As GET}
    get:
      summary: The live ponds
      responses:
        "200":
          description: Ponds
          content:
            application/json:
              schema: {type: object, properties: {ponds: {type: array, items: {$ref: "#/components/schemas/pond"}}}}
  /api/v1/ponds/{name}:
    parameters:
      - {name: name, in: path, required: true, schema: {type: string, pattern: "^[A-Za-z0-9_.-]{1,64}$"}}
    get:
      summary: One pond, with its scene
      responses:
        "200": {description: The pond, content: {application/json: {schema: {$ref: "#/components/schemas/pond"}}}}
        "400": {$ref: "#/components/responses/error"}
        "404": {$ref: "#/components/responses/error"}
  /api/v1/ponds/{name}/impulses:
    parameters:
      - {name: name, in: path, required: true, schema: {type: string}}
    post:
      summary: Drop a pebble into a live pond (its viewers get the impulse message, viewer 0)
      requestBody:
        required: true
        content: {application/json: {schema: {$ref: "#/components/schemas/impulse"}}}
      responses:
        "201": {description: The impulse as broadcast, content: {application/json: {schema: {$ref: "../proto/ws/server.impulse.schema.json"}}}}
        "400": {$ref: "#/components/responses/error"}
        "404": {$ref: "#/components/responses/error"}
        "429": {$ref: "#/components/responses/error"}
  /livez:
    head:
      security: []
      summary: The GET's headers, no body
      responses:
        "200": {description: As GET}
    get:
      security: []
      summary: The process is up
      responses:
        "200": {description: '{"status":"ok"}'}
  /readyz:
    head:
      security: []
      summary: The GET's headers, no body
      responses:
        "200": {description: As GET}
    get:
      security: []
      summary: Ready once a backend is up; says which
      responses:
        "200": {description: '{"ready":true,"backend":"gl","renderer":"NVIDIA ...","note"?}'}
        "503": {description: '{"ready":false,"reason":...}'}
  /metrics:
    head:
      summary: The GET's headers, no body
      responses:
        "200": {description: As GET}
    get:
      summary: Prometheus text 0.0.4
      description: |
        pond_frames_rendered_total{backend}, pond_frame_seconds (histogram),
        pond_pass_seconds{pass} (histogram), pond_encode_seconds,
        pond_rest_render_seconds, pond_viewers, pond_ponds,
        pond_frames_sent_total, pond_frames_dropped_total,
        pond_viewer_stalls_total (a viewer owed a frame that nothing sent: a bug, logged; docs/server.md),
        pond_ws_messages_total, pond_errors_total{code},
        pond_http_responses_total{status}.
      responses:
        "200": {description: metrics, content: {text/plain: {schema: {type: string}}}}
  /ws:
    get:
      security: []
      summary: WebSocket upgrade to the live protocol (proto/ws/README.md)
      parameters:
        - {name: pond, in: query, schema: {type: string, default: default}}
        - {name: token, in: query, schema: {type: string}}
      responses:
        "101": {description: Switching protocols}
        "400": {$ref: "#/components/responses/error"}
        "403": {$ref: "#/components/responses/error"}
        "503": {$ref: "#/components/responses/error"}
  /{path}:
    head:
      security: []
      summary: The file's headers (its Content-Length), the file not read
      parameters:
        - {name: path, in: path, required: true, schema: {type: string}}
      responses:
        "200": {description: As GET}
        "404": {$ref: "#/components/responses/error"}
    get:
      security: []
      summary: The static web client (--web DIR, default ./web); / is index.html
      description: No '..' segments, hidden files or backslashes, percent-encoded or not (400); only files under the directory.
      parameters:
        - {name: path, in: path, required: true, schema: {type: string}}
      responses:
        "200": {description: The file with its MIME type}
        "404": {$ref: "#/components/responses/error"}
