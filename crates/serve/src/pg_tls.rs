//! TLS to PostgreSQL: reads the `sslmode` and `sslrootcert` of a store URL and builds the
//! rustls connector its connections use (docs/service.md, "TLS to PostgreSQL").
//!
//! The modes are libpq's: `disable` (plain), `prefer` (the default: TLS when the server offers
//! it, else plain; the certificate is not checked), `require` (TLS or no connection; the
//! certificate is not checked unless `sslrootcert` is given, which makes it `verify-ca`),
//! `verify-ca` (the certificate must chain to `sslrootcert`) and `verify-full` (and name the
//! host the URL connects to). The PostgreSQL client knows the first three; the verifying modes
//! are passed to it as `require` with the verification in the connector.

use std::path::PathBuf;
use std::sync::Arc;

use rustls::client::danger::{HandshakeSignatureValid, ServerCertVerified, ServerCertVerifier};
use rustls::client::WebPkiServerVerifier;
use rustls::crypto::{verify_tls12_signature, verify_tls13_signature, CryptoProvider};
use rustls::pki_types::pem::PemObject;
use rustls::pki_types::{CertificateDer, ServerName, UnixTime};
use rustls::{CertificateError, ClientConfig, DigitallySignedStruct, RootCertStore};
use tokio_postgres_rustls::MakeRustlsConnect;

use crate::error::{StoreError, StoreResult};

/// How a connection's server certificate is checked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Verify {
    /// Not at all (`prefer`, `require`): the connection is encrypted, the server unproven.
    None,
    /// It chains to the certificates of this file (`verify-ca`).
    Ca(PathBuf),
    /// It chains to them and names the host (`verify-full`).
    Full(PathBuf),
}

/// Splits the TLS options off `url`: the URL the PostgreSQL client reads (with `sslmode`
/// `require` in place of `verify-ca`/`verify-full` and without `sslrootcert`) and how the
/// certificate is checked. Other values of `sslmode` are left for the client to accept or
/// refuse.
pub(crate) fn split(url: &str) -> StoreResult<(String, Verify)> {
    let Some((base, query)) = url.split_once('?') else {
        return Ok((url.to_string(), Verify::None));
    };
    let mut mode: Option<String> = None;
    let mut root: Option<PathBuf> = None;
    let mut kept: Vec<&str> = Vec::new();
    for pair in query.split('&').filter(|p| !p.is_empty()) {
        let (key, value) = pair.split_once('=').unwrap_or((pair, ""));
        match key {
            "sslmode" => mode = Some(value.to_string()),
            "sslrootcert" => root = Some(PathBuf::from(percent_decode(value)?)),
            _ => kept.push(pair),
        }
    }
    let verify = match (mode.as_deref(), root) {
        (Some("verify-full"), Some(r)) => Verify::Full(r),
        (Some("verify-ca") | Some("require"), Some(r)) => Verify::Ca(r),
        (Some(m @ ("verify-full" | "verify-ca")), None) => {
            return Err(StoreError::Tls(format!(
                "sslmode={m} needs sslrootcert=FILE (the CA certificates, PEM)"
            )))
        }
        (m, Some(_)) => {
            return Err(StoreError::Tls(format!(
                "sslrootcert is read with sslmode=require, verify-ca or verify-full, not {}",
                m.map_or("the default prefer".to_string(), |m| format!("sslmode={m}"))
            )))
        }
        (_, None) => Verify::None,
    };
    let mut params: Vec<String> = kept.iter().map(|p| p.to_string()).collect();
    match mode.as_deref() {
        Some("verify-full" | "verify-ca") => params.push("sslmode=require".into()),
        Some(m) => params.push(format!("sslmode={m}")),
        None => {}
    }
    let mut out = base.to_string();
    if !params.is_empty() {
        out.push('?');
        out.push_str(&params.join("&"));
    }
    Ok((out, verify))
}

/// `%XX` escapes of a URL's value decoded (a path in `sslrootcert`).
fn percent_decode(s: &str) -> StoreResult<String> {
    let bad = || StoreError::Tls(format!("sslrootcert `{s}`: a bad %-escape"));
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = s.get(i + 1..i + 3).ok_or_else(bad)?;
            out.push(u8::from_str_radix(hex, 16).map_err(|_| bad())?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| bad())
}

/// The connector for `verify`: rustls with the ring provider, the certificates of its file
/// loaded now (a file that does not load is refused at start, not at the first connection).
pub(crate) fn connector(verify: &Verify) -> StoreResult<MakeRustlsConnect> {
    let provider = Arc::new(ring_provider());
    let verifier: Arc<dyn ServerCertVerifier> = match verify {
        Verify::None => Arc::new(Unverified(Arc::clone(&provider))),
        Verify::Ca(path) => Arc::new(ChainOnly(webpki(path, &provider)?)),
        Verify::Full(path) => webpki(path, &provider)?,
    };
    let config = ClientConfig::builder_with_provider(provider)
        .with_safe_default_protocol_versions()
        .map_err(|e| StoreError::Tls(e.to_string()))?
        .dangerous()
        .with_custom_certificate_verifier(verifier)
        .with_no_client_auth();
    Ok(MakeRustlsConnect::new(config))
}

/// rustls's ring provider. rustls marks it deprecated because ring has no post-quantum key
/// exchange (X25519, P-256 and P-384 only); its other provider, aws-lc-rs, is a large C build
/// this project does not take on for the store's connections.
#[allow(deprecated)]
fn ring_provider() -> CryptoProvider {
    rustls::crypto::ring::default_provider()
}

/// The standard verifier with the roots of `path`.
fn webpki(
    path: &std::path::Path,
    provider: &Arc<CryptoProvider>,
) -> StoreResult<Arc<WebPkiServerVerifier>> {
    let shown = path.display();
    let mut roots = RootCertStore::empty();
    let certs = CertificateDer::pem_file_iter(path)
        .map_err(|e| StoreError::Tls(format!("sslrootcert {shown}: {e}")))?;
    for cert in certs {
        let cert = cert.map_err(|e| StoreError::Tls(format!("sslrootcert {shown}: {e}")))?;
        roots
            .add(cert)
            .map_err(|e| StoreError::Tls(format!("sslrootcert {shown}: {e}")))?;
    }
    if roots.is_empty() {
        return Err(StoreError::Tls(format!(
            "sslrootcert {shown}: no certificate in it"
        )));
    }
    WebPkiServerVerifier::builder_with_provider(Arc::new(roots), Arc::clone(provider))
        .build()
        .map_err(|e| StoreError::Tls(format!("sslrootcert {shown}: {e}")))
}

/// `prefer` and `require` without roots: any certificate; the handshake's signatures are
/// still checked (the connection is encrypted to whoever holds the certificate's key).
#[derive(Debug)]
struct Unverified(Arc<CryptoProvider>);

impl ServerCertVerifier for Unverified {
    fn verify_server_cert(
        &self,
        _end_entity: &CertificateDer<'_>,
        _intermediates: &[CertificateDer<'_>],
        _server_name: &ServerName<'_>,
        _ocsp_response: &[u8],
        _now: UnixTime,
    ) -> Result<ServerCertVerified, rustls::Error> {
        Ok(ServerCertVerified::assertion())
    }

    fn verify_tls12_signature(
        &self,
        message: &[u8],
        cert: &CertificateDer<'_>,
        dss: &DigitallySignedStruct,
    ) -> Result<HandshakeSignatureValid, rustls::Error> {
        verify_tls12_signature(
            message,
            cert,
            dss,
            &self.0.signature_verification_algorithms,
        )
    }

    fn verify_tls13_signature(
        &self,
        message: &[u8],
        cert: &CertificateDer<'_>,
        dss: &DigitallySignedStruct,
    ) -> Result<HandshakeSignatureValid, rustls::Error> {
        verify_tls13_signature(
            message,
            cert,
            dss,
            &self.0.signature_verification_algorithms,
        )
    }

    fn supported_verify_schemes(&self) -> Vec<rustls::SignatureScheme> {
        self.0.signature_verification_algorithms.supported_schemes()
    }
}

/// `verify-ca`: the standard verifier, a certificate for another name accepted.
#[derive(Debug)]
struct ChainOnly(Arc<WebPkiServerVerifier>);

impl ServerCertVerifier for ChainOnly {
    fn verify_server_cert(
        &self,
        end_entity: &CertificateDer<'_>,
        intermediates: &[CertificateDer<'_>],
        server_name: &ServerName<'_>,
        ocsp_response: &[u8],
        now: UnixTime,
    ) -> Result<ServerCertVerified, rustls::Error> {
        match self
            .0
            .verify_server_cert(end_entity, intermediates, server_name, ocsp_response, now)
        {
            Err(rustls::Error::InvalidCertificate(
                CertificateError::NotValidForName | CertificateError::NotValidForNameContext { .. },
            )) => Ok(ServerCertVerified::assertion()),
            other => other,
        }
    }

    fn verify_tls12_signature(
        &self,
        message: &[u8],
        cert: &CertificateDer<'_>,
        dss: &DigitallySignedStruct,
    ) -> Result<HandshakeSignatureValid, rustls::Error> {
        self.0.verify_tls12_signature(message, cert, dss)
    }

    fn verify_tls13_signature(
        &self,
        message: &[u8],
        cert: &CertificateDer<'_>,
        dss: &DigitallySignedStruct,
    ) -> Result<HandshakeSignatureValid, rustls::Error> {
        self.0.verify_tls13_signature(message, cert, dss)
    }

    fn supported_verify_schemes(&self) -> Vec<rustls::SignatureScheme> {
        self.0.supported_verify_schemes()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_verifying_modes_reach_the_client_as_require() {
        let (u, v) = split(
            "postgres://u@h/db?sslmode=verify-full&sslrootcert=%2Ftmp%2Fca.pem&application_name=x",
        )
        .unwrap();
        assert_eq!(u, "postgres://u@h/db?application_name=x&sslmode=require");
        assert_eq!(v, Verify::Full(PathBuf::from("/tmp/ca.pem")));
        let (u, v) = split("postgres://u@h/db?sslmode=require&sslrootcert=/c.pem").unwrap();
        assert_eq!(u, "postgres://u@h/db?sslmode=require");
        assert_eq!(v, Verify::Ca(PathBuf::from("/c.pem")));
        let (u, v) = split("postgres://u@h/db?sslmode=disable").unwrap();
        assert_eq!(u, "postgres://u@h/db?sslmode=disable");
        assert_eq!(v, Verify::None);
        let (u, v) = split("postgres://u@h/db").unwrap();
        assert_eq!(u, "postgres://u@h/db");
        assert_eq!(v, Verify::None);
        // Unknown modes are the client's to refuse.
        let (u, _) = split("postgres://u@h/db?sslmode=bogus").unwrap();
        assert_eq!(u, "postgres://u@h/db?sslmode=bogus");
    }

    #[test]
    fn a_root_certificate_without_a_verifying_mode_is_refused() {
        for url in [
            "postgres://u@h/db?sslmode=verify-full",
            "postgres://u@h/db?sslmode=verify-ca",
            "postgres://u@h/db?sslrootcert=/c.pem",
            "postgres://u@h/db?sslmode=disable&sslrootcert=/c.pem",
            "postgres://u@h/db?sslmode=require&sslrootcert=%zz",
        ] {
            assert!(matches!(split(url), Err(StoreError::Tls(_))), "{url}");
        }
    }

    #[test]
    fn a_missing_root_file_is_refused_at_start() {
        let e = connector(&Verify::Full(PathBuf::from("/nonexistent/ca.pem"))).err();
        assert!(
            matches!(&e, Some(StoreError::Tls(m)) if m.contains("/nonexistent/ca.pem")),
            "{e:?}"
        );
    }
}
