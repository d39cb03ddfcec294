;;; raykit-eglot-test.el --- raykit's language server under Emacs eglot  -*- lexical-binding: t; -*-
;; Run as: RAYKIT_BIN=/path/to/raykit emacs --batch -l raykit-eglot-test.el SCENE
;; Prints "ok: <check>" per check; exits non-zero on the first failure.

(require 'eglot)
(require 'flymake)

(define-derived-mode rayshade-mode prog-mode "Rayshade"
  (setq-local comment-start "/* ")
  (setq-local comment-end " */"))
(add-to-list 'auto-mode-alist '("\\.ray\\'" . rayshade-mode))
(add-to-list 'eglot-server-programs `(rayshade-mode ,(getenv "RAYKIT_BIN") "lsp"))

(defun raykit-check (what ok &optional detail)
  (if ok
      (princ (format "ok: %s\n" what))
    (princ (format "FAILED: %s %S\n" what detail))
    (kill-emacs 1)))

(defun raykit-wait (predicate seconds)
  (let ((deadline (+ (float-time) seconds)))
    (while (and (not (funcall predicate)) (< (float-time) deadline))
      (accept-process-output nil 0.05))
    (funcall predicate)))

(let* ((scene (expand-file-name (car command-line-args-left)))
       (default-directory (file-name-directory scene)))
  (setq command-line-args-left nil)
  ;; The scene's folder is the project, VC or not.
  (setq project-find-functions (list (lambda (_dir) (cons 'transient default-directory))))
  (find-file scene)
  (raykit-check "rayshade-mode" (eq major-mode 'rayshade-mode))
  (let ((server (eglot--connect '(rayshade-mode)
                                (project-current)
                                'eglot-lsp-server
                                (list (getenv "RAYKIT_BIN") "lsp")
                                "rayshade")))
    (raykit-check "eglot connected" (jsonrpc-running-p server))
    (raykit-check "eglot manages the buffer" (raykit-wait (lambda () eglot--managed-mode) 10))
    (setq-local flymake-diagnostic-functions '(eglot-flymake-backend))
    (flymake-mode 1)
    (flymake-start)
    (raykit-check "diagnostics arrive"
                  (raykit-wait (lambda () (progn (flymake-start) (flymake-diagnostics))) 15)
                  (flymake-diagnostics))
    (goto-char (point-min))
    (search-forward "fov")
    (backward-char 1)
    (let ((hover (jsonrpc-request server :textDocument/hover
                                  (eglot--TextDocumentPositionParams))))
      (raykit-check "hover on fov shows the derived vfov"
                    (string-match-p "33\\.75" (plist-get (plist-get hover :contents) :value))
                    hover))
    ;; What `eglot-shutdown' sends (eglot 1.9: `shutdown' with params
    ;; null, then `exit'); eglot itself then deletes the process at once,
    ;; so the server is asked and watched here by hand.
    (let ((process (jsonrpc--process server)))
      (raykit-check "shutdown with params null is accepted"
                    (condition-case failure
                        (progn (jsonrpc-request server :shutdown nil :timeout 5) t)
                      (error (ignore (princ (format "%S\n" failure))))))
      (jsonrpc-notify server :exit nil)
      (raykit-check "the server exits on `exit'"
                    (raykit-wait (lambda () (not (process-live-p process))) 10))
      (raykit-check "with status 0" (eq (process-exit-status process) 0)
                    (process-exit-status process)))))
(princ "raykit eglot: all checks passed\n")
(kill-emacs 0)
